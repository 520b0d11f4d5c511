#include "client/graspctl/html_page.h"

#include <charconv>
#include <cmath>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "client/graspctl/viewer_bundle.h"

namespace graspd::cli {
namespace {

// Shortest round-trip text of the float nearest to x: ~9 significant digits, plenty for a
// display (1e-7 of the unit ball) at half the size of doubles.
void AppendFloat(std::string& out, double x) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, static_cast<float>(x));
  if (ec != std::errc()) {
    out += '0';
    return;
  }
  out.append(buffer, end);
}

std::string GeometryJson(const MeshHierarchy& h) {
  std::string out = "[";
  for (int l = 0; l < h.num_levels(); ++l) {
    const TriangleMesh& mesh = h.level(l).mesh_N;
    absl::StrAppend(&out, l ? "," : "", "{\"level\":", l, ",\"faces\":", mesh.num_faces(),
                    ",\"vertices\":[");
    bool first = true;
    for (const Vec3& v : mesh.vertices) {
      for (int k = 0; k < 3; ++k) {
        if (!first) out += ',';
        first = false;
        AppendFloat(out, v[k]);
      }
    }
    out += "],\"triangles\":[";
    first = true;
    for (const auto& f : mesh.faces) {
      absl::StrAppend(&out, first ? "" : ",", f[0], ",", f[1], ",", f[2]);
      first = false;
    }
    out += "]}";
  }
  out += "]";
  return out;
}

nlohmann::json Point(const Vec3& p) { return {p.x(), p.y(), p.z()}; }

// The contact points of every grasp on a level's path.
nlohmann::json PathsJson(const nlohmann::json& plan, const MeshHierarchy& h) {
  nlohmann::json paths = nlohmann::json::array();
  for (const auto& level : plan.at("levels")) {
    if (!level.contains("path")) continue;
    const int l = level.at("level").get<int>();
    const ContactSurface& surface = h.level(l).contacts;
    nlohmann::json steps = nlohmann::json::array();
    for (const auto& grasp : level.at("path")) {
      nlohmann::json points = nlohmann::json::array();
      for (const auto& face : grasp) points.push_back(Point(surface.midpoint(face.get<int>())));
      steps.push_back(std::move(points));
    }
    paths.push_back({{"level", l}, {"midpoints", std::move(steps)}});
  }
  return paths;
}

absl::Status CheckFaces(const nlohmann::json& faces, int level, int num_faces,
                        const std::string& what) {
  for (const auto& f : faces) {
    const int64_t face = f.get<int64_t>();
    if (face < 0 || face >= num_faces) {
      return absl::InvalidArgumentError(absl::StrCat(what, " names face ", face, " of level ",
                                                     level, ", which has ", num_faces, " faces"));
    }
  }
  return absl::OkStatus();
}

absl::Status CheckPlan(const nlohmann::json& plan, const MeshHierarchy& h,
                       const std::string& mesh_name) {
  std::vector<int64_t> rebuilt;
  for (int l = 0; l < h.num_levels(); ++l) rebuilt.push_back(h.level(l).contacts.num_faces());
  const auto planned = plan.at("mesh").at("level_faces").get<std::vector<int64_t>>();
  if (planned != rebuilt) {
    return absl::InvalidArgumentError(absl::StrCat(
        "the plan is not for ", mesh_name, ": its levels have [", absl::StrJoin(planned, " "),
        "] faces, the hierarchy rebuilt from ", mesh_name, " with the plan's parameters (levels ",
        h.options().coarsening_steps, ", top_faces ", h.options().top_faces, ") has [",
        absl::StrJoin(rebuilt, " "), "]"));
  }
  for (const auto& level : plan.at("levels")) {
    const int l = level.at("level").get<int>();
    if (l < 0 || l >= h.num_levels()) {
      return absl::InvalidArgumentError(absl::StrCat("the plan has a level ", l));
    }
    const int n = h.level(l).contacts.num_faces();
    if (auto s = CheckFaces(level.at("grasp_faces"), l, n, "a grasp"); !s.ok()) return s;
    if (level.contains("path")) {
      for (const auto& grasp : level.at("path")) {
        if (auto s = CheckFaces(grasp, l, n, "a path"); !s.ok()) return s;
      }
    }
  }
  const auto& final_grasp = plan.at("final");
  const auto& faces = final_grasp.at("faces");
  const ContactSurface& surface = h.level(0).contacts;
  if (auto s = CheckFaces(faces, 0, surface.num_faces(), "the final grasp"); !s.ok()) return s;
  const auto& contacts = final_grasp.at("contacts");
  if (contacts.size() != faces.size()) {
    return absl::InvalidArgumentError("the final grasp has not as many contacts as faces");
  }
  for (size_t i = 0; i < faces.size(); ++i) {
    const Vec3& m = surface.midpoint(faces[i].get<int>());
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 += std::pow(contacts[i].at(k).get<double>() - m[k], 2);
    if (std::sqrt(d2) > 1e-6) {
      return absl::InvalidArgumentError(absl::StrCat(
          "the plan is not for ", mesh_name, ": its final contact ", i, " is not at face ",
          faces[i].get<int>(), "'s midpoint (off by ", std::sqrt(d2), " normalised units)"));
    }
  }
  return absl::OkStatus();
}

}  // namespace

bool ViewerAvailable() { return !ViewerBundle().empty(); }

absl::Status ViewerUnavailableError() {
  return absl::FailedPreconditionError(
      "graspctl was built without the viewer; rebuild with -DGRASPD_BUILD_VIEWER=ON (needs node "
      "and npm, which scripts/bootstrap.sh installs)");
}

absl::Status CheckPlanMatchesHierarchy(const nlohmann::json& plan, const MeshHierarchy& hierarchy,
                                       const std::string& mesh_name) {
  try {
    return CheckPlan(plan, hierarchy, mesh_name);
  } catch (const nlohmann::json::exception& e) {
    return absl::InvalidArgumentError(
        absl::StrCat("not a graspctl plan JSON (graspctl plan --json): ", e.what()));
  }
}

absl::StatusOr<std::string> ViewerSceneJson(const nlohmann::json& plan,
                                            const MeshHierarchy& hierarchy,
                                            const std::string& mesh_name) {
  if (auto s = CheckPlanMatchesHierarchy(plan, hierarchy, mesh_name); !s.ok()) return s;
  std::string text;
  try {
    const nlohmann::json head = {{"format", "graspd-viewer-scene"}, {"version", 1}};
    std::string h = head.dump();
    h.pop_back();  // the closing brace: more members follow
    text =
        absl::StrCat(h, ",\"plan\":", plan.dump(), ",\"paths\":", PathsJson(plan, hierarchy).dump(),
                     ",\"geometry\":", GeometryJson(hierarchy), "}");
  } catch (const nlohmann::json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("cannot write the plan: ", e.what()));
  }
  // '<' only occurs inside JSON strings, where \u003c means the same: no "</script>", no "<!--".
  std::string escaped;
  escaped.reserve(text.size());
  for (char c : text) {
    if (c == '<') {
      escaped += "\\u003c";
    } else {
      escaped += c;
    }
  }
  return escaped;
}

std::string ViewerHtml(const std::string& title, const std::string& scene_json) {
  std::string safe_title;
  for (char c : title) {
    switch (c) {
      case '<':
        safe_title += "&lt;";
        break;
      case '>':
        safe_title += "&gt;";
        break;
      case '&':
        safe_title += "&amp;";
        break;
      case '"':
        safe_title += "&quot;";
        break;
      default:
        safe_title += c;
    }
  }
  const std::string_view bundle = ViewerBundle();
  std::string page =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<meta name=\"generator\" content=\"graspctl (graspd)\">\n<title>";
  page.reserve(page.size() + safe_title.size() + scene_json.size() + bundle.size() + 512);
  page += safe_title;
  page +=
      "</title>\n</head>\n<body>\n"
      "<noscript>This page shows a graspd plan in 3-D and needs JavaScript.</noscript>\n"
      "<script type=\"application/json\" id=\"graspd-scene\">";
  page += scene_json;
  page += "</script>\n<script>";
  page.append(bundle.data(), bundle.size());
  page += "</script>\n</body>\n</html>\n";
  return page;
}

absl::Status WriteViewerPage(const std::string& path, const nlohmann::json& plan,
                             const MeshHierarchy& hierarchy, const std::string& mesh_name) {
  if (!ViewerAvailable()) return ViewerUnavailableError();
  auto scene = ViewerSceneJson(plan, hierarchy, mesh_name);
  if (!scene.ok()) return scene.status();
  std::ofstream out(path, std::ios::binary);
  out << ViewerHtml("graspd plan: " + mesh_name, *scene);
  out.close();
  if (!out) return absl::UnavailableError(absl::StrCat("cannot write ", path));
  return absl::OkStatus();
}

}  // namespace graspd::cli
