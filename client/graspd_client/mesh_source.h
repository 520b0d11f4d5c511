// A mesh file as a client holds it: its bytes, the name and format hint it is uploaded with,
// and its mesh id (the SHA-256 of the bytes), which the client can compute without asking.
//
//   ASSIGN_OR_RETURN(MeshSource mesh, MeshSource::FromFile("bunny.obj"));
//   mesh.id();  // what UploadMesh returns for these bytes, and what Plan takes
#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "graspd/v1/graspd.pb.h"

namespace graspd::client {

class MeshSource {
 public:
  // `file_name` is used by the server to guess the format (when `format` is unspecified) and
  // in its logs.
  MeshSource(std::string bytes, std::string file_name,
             v1::MeshFormat format = v1::MESH_FORMAT_UNSPECIFIED);

  // Reads the whole file. NotFound if it cannot be opened.
  static absl::StatusOr<MeshSource> FromFile(const std::string& path,
                                             v1::MeshFormat format = v1::MESH_FORMAT_UNSPECIFIED);

  const std::string& bytes() const { return bytes_; }
  const std::string& file_name() const { return file_name_; }
  v1::MeshFormat format() const { return format_; }
  const std::string& id() const { return id_; }

 private:
  std::string bytes_;
  std::string file_name_;
  v1::MeshFormat format_;
  std::string id_;
};

}  // namespace graspd::client
