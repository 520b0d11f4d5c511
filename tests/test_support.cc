#include "tests/test_support.h"

#include <zlib.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include "nlohmann/json.hpp"

namespace graspd::testing {
namespace {

Vec3 ToVec3(const nlohmann::json& j) {
  return Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

nlohmann::json LoadVectorsJson(const std::string& file = "quality_vectors.json") {
  return nlohmann::json::parse(ReadFileOrDie(TestDataPath(file)));
}

}  // namespace

std::string TestDataPath(const std::string& relative) {
  return std::string(GRASPD_TEST_DATA_DIR) + "/" + relative;
}

std::string ReadFileOrDie(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::cerr << "cannot read test file " << path << "\n";
    std::abort();
  }
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

std::vector<QualityVector> LoadQualityVectors(const std::string& file) {
  const nlohmann::json doc = LoadVectorsJson(file);
  std::vector<QualityVector> vectors;
  for (const auto& v : doc.at("vectors")) {
    QualityVector q;
    q.id = v.at("id").get<int>();
    q.mesh = v.at("mesh").get<std::string>();
    q.faces = v.at("faces").get<std::vector<int>>();
    for (const auto& c : v.at("contacts")) q.contacts.push_back(ToVec3(c));
    for (const auto& n : v.at("normals")) q.normals.push_back(ToVec3(n));
    q.mu = v.value("mu", 1.0);
    q.k = v.value("k", 8);
    if (v.contains("com") && !v["com"].is_null()) q.com = ToVec3(v["com"]);
    q.rho = v.value("rho", 1.0);
    q.r = v.value("r", 0.5);
    q.alpha = v.value("alpha", 4.0);
    q.soft_finger = v.value("contact_model", "point") == "soft_finger";
    q.gamma = v.value("gamma", 0.0);
    q.q = v.at("Q").get<double>();
    q.reachability = v.at("R").get<double>();
    q.theta = v.at("theta").get<double>();
    q.force_closed = v.at("force_closed").get<bool>();
    if (v.contains("hull_margin") && !v["hull_margin"].is_null()) {
      q.hull_margin = v["hull_margin"].get<double>();
    }
    vectors.push_back(std::move(q));
  }
  return vectors;
}

std::vector<ReferenceMesh> LoadReferenceMeshes() {
  const nlohmann::json doc = LoadVectorsJson();
  std::vector<ReferenceMesh> meshes;
  for (const auto& m : doc.at("meshes")) {
    ReferenceMesh r;
    r.file = m.at("file").get<std::string>();
    r.vertices = m.at("vertices").get<int>();
    r.faces = m.at("faces").get<int>();
    r.normalization_center = ToVec3(m.at("normalization_center"));
    r.normalization_scale = m.at("normalization_scale").get<double>();
    meshes.push_back(std::move(r));
  }
  return meshes;
}

std::string Gzip(const std::string& plain) {
  z_stream z{};
  if (deflateInit2(&z, 9, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) std::abort();
  std::string out(deflateBound(&z, plain.size()), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(plain.data()));
  z.avail_in = static_cast<uInt>(plain.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  if (deflate(&z, Z_FINISH) != Z_STREAM_END) std::abort();
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

double TestScale() {
  const char* s = std::getenv("GRASPD_TEST_SCALE");
  if (s == nullptr) return 1.0;
  const double v = std::atof(s);
  return v > 0 ? v : 1.0;
}

}  // namespace graspd::testing
