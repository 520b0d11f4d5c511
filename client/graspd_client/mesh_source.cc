#include "client/graspd_client/mesh_source.h"

#include <fstream>
#include <sstream>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/common/content_hash.h"

namespace graspd::client {

MeshSource::MeshSource(std::string bytes, std::string file_name, v1::MeshFormat format)
    : bytes_(std::move(bytes)),
      file_name_(std::move(file_name)),
      format_(format),
      id_(Sha256Hex(bytes_)) {}

absl::StatusOr<MeshSource> MeshSource::FromFile(const std::string& path, v1::MeshFormat format) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open mesh file ", path));
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) return absl::DataLossError(absl::StrCat("cannot read mesh file ", path));
  const size_t slash = path.find_last_of('/');
  return MeshSource(std::move(bytes).str(),
                    slash == std::string::npos ? path : path.substr(slash + 1), format);
}

}  // namespace graspd::client
