// Links graspd::client and nothing else (tests/build/link_dependencies_test checks its shared
// libraries): a mesh id computed, a request filled and a reply read back, so that the client
// library, the conversions and the content hash are all in the binary.
#include <iostream>

#include "client/graspd_client/conversions.h"
#include "client/graspd_client/graspd_client.h"
#include "client/graspd_client/mesh_source.h"

int main() {
  const graspd::client::MeshSource mesh("v 0 0 0\n", "probe.obj");
  graspd::v1::PlanRequest request;
  graspd::client::SolverParametersToProto(graspd::SolverParameters{}, request.mutable_parameters());
  const graspd::RunResult run = graspd::client::RunResultFromProto(graspd::v1::RunResult{});
  std::cout << mesh.id() << " " << request.parameters().contacts() << " " << run.run << "\n";
  return 0;
}
