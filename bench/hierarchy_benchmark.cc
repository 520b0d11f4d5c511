// Mesh hierarchy build times (Sec. IV-B): a small harness that prints numbers.
//
//   hierarchy_benchmark                      bunny: median of 7 builds + a per-stage breakdown
//   hierarchy_benchmark --scaling            build time vs size (midpoint 1->4 subdivision)
//   hierarchy_benchmark --mesh spot.obj --subdiv 3 [--no-build]
//                                            one size, once: for `/usr/bin/time -v` (peak RSS);
//                                            --no-build measures the input alone
//   hierarchy_benchmark --mesh NAME --subdiv K --stages   per-stage times for that input
//   hierarchy_benchmark --load [--mesh NAME]  loading alone (parse, join, validate, orient:
//                                            LoadMeshFromBytes on bytes in memory), median of
//                                            --repeats (default 7); every bundled mesh without
//                                            --mesh
//   --repeats N                              builds per size (default 7, 3 in --scaling)
//   --simplifier edge|cgal|meshopt|compare   the levels' simplifier: edge (the default, core/
//                                            hierarchy/edge_collapse.h), cgal (CGAL's, as
//                                            before), meshopt (meshoptimizer, bench only);
//                                            compare alternates builds with all three in one
//                                            run and prints medians and ratios to cgal (bunny,
//                                            --scaling, --mesh)
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "bench/bench_meshes.h"
#include "bench/meshopt_simplification.h"
#include "core/cgal/quadric_simplification.h"
#include "core/hierarchy/edge_collapse.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "core/mesh/mesh_loader.h"

namespace {

using graspd::HierarchyOptions;
using graspd::LevelSimplifier;
using graspd::MeshHierarchy;
using graspd::TriangleMesh;
using Clock = std::chrono::steady_clock;
using graspd::SubdivideMidpoint;
using graspd::bench::LoadOrDie;
using graspd::bench::Median;
using graspd::bench::Subdivided;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// CPU seconds of the whole process (all threads): with other jobs on the machine, wall time
// is inflated by waiting for a core, CPU time much less so.
double ProcessCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The simplifiers --simplifier chooses from, and which one it chose (or all, side by side).
struct Simplifier {
  const char* name;
  HierarchyOptions options;
};
const Simplifier kSimplifiers[] = {
    {"edge", {.simplifier = LevelSimplifier::kEdgeCollapse}},
    {"cgal", {.simplifier = LevelSimplifier::kCgal}},
    {"meshopt", {.simplify_override = &graspd::bench::SimplifyLevelWithMeshopt}},
};
constexpr int kNumSimplifiers = 3;
int g_simplifier = 0;
bool g_compare = false;

MeshHierarchy BuildOrDie(const TriangleMesh& mesh,
                         const HierarchyOptions& options = kSimplifiers[g_simplifier].options) {
  absl::StatusOr<MeshHierarchy> h = MeshHierarchy::Build(mesh, options);
  if (!h.ok()) {
    std::fprintf(stderr, "build failed: %s\n", std::string(h.status().message()).c_str());
    std::exit(1);
  }
  return *std::move(h);
}

void PrintLevels(const MeshHierarchy& h) {
  std::printf("  levels:");
  for (int l = 0; l < h.num_levels(); ++l) {
    std::printf(" %d(target %lld)", h.level(l).mesh_N.num_faces(),
                static_cast<long long>(h.level(l).target_faces));
  }
  std::printf("%s\n", h.stopped_early() ? "  [stopped early]" : "");
  // FNV-1a of every level's vertex doubles and face indices: equal hashes, identical levels.
  std::printf("  level hashes:");
  for (int l = 0; l < h.num_levels(); ++l) {
    const TriangleMesh& m = h.level(l).mesh_N;
    uint64_t hash = 1469598103934665603ull;
    const auto mix = [&hash](const void* data, size_t bytes) {
      const auto* p = static_cast<const unsigned char*>(data);
      for (size_t i = 0; i < bytes; ++i) hash = (hash ^ p[i]) * 1099511628211ull;
    };
    for (const auto& v : m.vertices) mix(v.data(), 3 * sizeof(double));
    for (const auto& f : m.faces) mix(f.data(), f.size() * sizeof(f[0]));
    std::printf(" %016llx", static_cast<unsigned long long>(hash));
  }
  std::printf("\n");
}

struct Timing {
  double wall = 0;  // median seconds
  double cpu = 0;   // median process CPU seconds
};

// Every simplifier on `mesh`, builds alternating (edge, cgal, meshopt, edge, ...) so that all
// see the same machine load; prints medians, ratios to cgal and every hierarchy's levels.
void CompareBuilds(const TriangleMesh& mesh, int repeats) {
  std::vector<double> wall[kNumSimplifiers], cpu[kNumSimplifiers];
  MeshHierarchy last[kNumSimplifiers];
  for (int r = 0; r < repeats; ++r) {
    for (int k = 0; k < kNumSimplifiers; ++k) {
      const double c0 = ProcessCpuSeconds();
      const auto t0 = Clock::now();
      MeshHierarchy h = BuildOrDie(mesh, kSimplifiers[k].options);
      wall[k].push_back(Seconds(t0, Clock::now()));
      cpu[k].push_back(ProcessCpuSeconds() - c0);
      if (r + 1 == repeats) last[k] = std::move(h);
    }
  }
  for (int k = 0; k < kNumSimplifiers; ++k) {
    std::printf(
        "  %-7s build: median %.1f ms wall (min %.1f, max %.1f), median CPU %.1f ms over %d "
        "runs, ByteSize %.1f MB; cgal / %s: wall %.2fx, CPU %.2fx\n",
        kSimplifiers[k].name, 1e3 * Median(wall[k]),
        1e3 * *std::min_element(wall[k].begin(), wall[k].end()),
        1e3 * *std::max_element(wall[k].begin(), wall[k].end()), 1e3 * Median(cpu[k]), repeats,
        last[k].ByteSize() / 1e6, kSimplifiers[k].name, Median(wall[1]) / Median(wall[k]),
        Median(cpu[1]) / Median(cpu[k]));
    std::printf("  %-7s", kSimplifiers[k].name);
    PrintLevels(last[k]);
  }
}

// Medians of `repeats` builds of `mesh`.
Timing TimeBuilds(const TriangleMesh& mesh, int repeats, MeshHierarchy* last) {
  std::vector<double> wall, cpu;
  for (int r = 0; r < repeats; ++r) {
    const double c0 = ProcessCpuSeconds();
    const auto t0 = Clock::now();
    MeshHierarchy h = BuildOrDie(mesh);
    wall.push_back(Seconds(t0, Clock::now()));
    cpu.push_back(ProcessCpuSeconds() - c0);
    if (r + 1 == repeats && last != nullptr) *last = std::move(h);
  }
  return {Median(wall), Median(cpu)};
}

// The stages of Build, timed one by one on the same data.
void StageBreakdown(const TriangleMesh& mesh_O) {
  const auto t0 = Clock::now();
  const graspd::NormalizingFrame frame = graspd::ComputeNormalizingFrame(mesh_O);
  TriangleMesh level = graspd::TransformToNormalized(mesh_O, frame);
  const auto t1 = Clock::now();
  std::printf("  normalise: %.1f ms\n", 1e3 * Seconds(t0, t1));
  const int64_t f0 = mesh_O.num_faces();
  const double gamma = std::pow(100.0 / static_cast<double>(f0), 1.0 / 4);
  std::vector<TriangleMesh> levels = {level};
  for (int l = 1; l <= 4; ++l) {
    const int64_t target =
        l == 4 ? 100 : std::llround(static_cast<double>(f0) * std::pow(gamma, l));
    for (bool split : {false, true}) {
      graspd::QuadricSimplificationStats stats;
      const double c0 = ProcessCpuSeconds();
      const auto a = Clock::now();
      absl::StatusOr<TriangleMesh> alt = graspd::SimplifyByQuadrics(
          levels.back(), target, {.allow_parallel_split = split}, &stats);
      const auto b = Clock::now();
      const double c1 = ProcessCpuSeconds();
      if (!alt.ok() || (split && !stats.split)) continue;
      std::printf("  simplify %d -> %d (target %lld) %-10s: %.1f ms wall, %.1f ms CPU",
                  levels.back().num_faces(), alt->num_faces(), static_cast<long long>(target),
                  split ? "cgal split" : "cgal", 1e3 * Seconds(a, b), 1e3 * (c1 - c0));
      if (split) {
        std::printf(" (cut %lld edges, stitched %lld faces)",
                    static_cast<long long>(stats.cut_edges),
                    static_cast<long long>(stats.stitched_faces));
      }
      std::printf("\n");
    }
    for (int k : {0, 2}) {
      const double c0 = ProcessCpuSeconds();
      const auto a = Clock::now();
      graspd::EdgeCollapseStats edge_stats;
      absl::StatusOr<TriangleMesh> fast =
          k == 0 ? graspd::SimplifyByEdgeCollapse(levels.back(), target, &edge_stats)
                 : graspd::bench::SimplifyOntoInputVertices(levels.back(), target);
      const auto b = Clock::now();
      const double c1 = ProcessCpuSeconds();
      if (fast.ok()) {
        std::printf("  simplify %d -> %d (target %lld) %-10s: %.1f ms wall, %.1f ms CPU",
                    levels.back().num_faces(), fast->num_faces(), static_cast<long long>(target),
                    kSimplifiers[k].name, 1e3 * Seconds(a, b), 1e3 * (c1 - c0));
        if (k == 0) {
          std::printf(" (%d passes, %lld collapses, %lld vertices locked)", edge_stats.passes,
                      static_cast<long long>(edge_stats.collapses),
                      static_cast<long long>(edge_stats.locked_vertices));
        }
        std::printf("\n");
      } else {
        std::printf("  %s: %s\n", kSimplifiers[k].name,
                    std::string(fast.status().message()).c_str());
      }
    }
    // The next level as the default build makes it.
    absl::StatusOr<TriangleMesh> next = graspd::SimplifyByEdgeCollapse(levels.back(), target);
    if (!next.ok()) break;
    levels.push_back(*std::move(next));
  }
  for (size_t l = 0; l < levels.size(); ++l) {
    const auto a = Clock::now();
    graspd::ContactSurface contacts(levels[l]);
    const auto b = Clock::now();
    const graspd::NormalizingFrame own = graspd::ComputeNormalizingFrame(levels[l]);
    graspd::FaceMatcher matcher(contacts, own);
    const auto c = Clock::now();
    std::printf(
        "  level %zu (%d faces): contact surface + adjacency %.1f ms, frame + k-d tree %.1f ms\n",
        l, levels[l].num_faces(), 1e3 * Seconds(a, b), 1e3 * Seconds(b, c));
  }
}

int Bunny(int repeats) {
  const auto t0 = Clock::now();
  const TriangleMesh mesh = LoadOrDie("stanford-bunny.obj");
  std::printf("bunny: %d faces, %d vertices (load %.1f ms)\n", mesh.num_faces(),
              mesh.num_vertices(), 1e3 * Seconds(t0, Clock::now()));
  if (g_compare) CompareBuilds(mesh, repeats);
  MeshHierarchy h;
  std::vector<double> times, cpu;
  for (int r = 0; r < repeats; ++r) {
    const double c0 = ProcessCpuSeconds();
    const auto a = Clock::now();
    h = BuildOrDie(mesh);
    times.push_back(Seconds(a, Clock::now()));
    cpu.push_back(ProcessCpuSeconds() - c0);
  }
  std::printf(
      "  build (u=4, o=100, %s): median %.1f ms wall over %d runs (min %.1f, max %.1f); "
      "median CPU %.1f ms\n",
      kSimplifiers[g_simplifier].name, 1e3 * Median(times), repeats,
      1e3 * *std::min_element(times.begin(), times.end()),
      1e3 * *std::max_element(times.begin(), times.end()), 1e3 * Median(cpu));
  PrintLevels(h);
  std::printf("  ByteSize %.1f MB, serialised %.1f MB\n", h.ByteSize() / 1e6,
              h.Serialize().size() / 1e6);
  const auto s0 = Clock::now();
  const std::string blob = h.Serialize();
  const auto s1 = Clock::now();
  absl::StatusOr<MeshHierarchy> back = MeshHierarchy::Deserialize(blob);
  const auto s2 = Clock::now();
  std::printf("  serialise %.1f ms, deserialise (rebuilds adjacency + trees) %.1f ms%s\n",
              1e3 * Seconds(s0, s1), 1e3 * Seconds(s1, s2), back.ok() ? "" : " FAILED");
  {
    // The hill-climbing hot path: N^eta of every level-0 face into one reused buffer.
    const graspd::ContactSurface& s = h.level(0).contacts;
    std::vector<int32_t> buffer;
    for (int eta : {1, 2}) {
      size_t total = 0;
      const auto a = Clock::now();
      for (int f = 0; f < s.num_faces(); ++f) {
        s.NeighbourhoodInto(f, eta, &buffer);
        total += buffer.size();
      }
      const double sec = Seconds(a, Clock::now());
      std::printf("  level-0 N^%d: %.0f ns per face, %.1f faces on average\n", eta,
                  1e9 * sec / s.num_faces(), static_cast<double>(total) / s.num_faces());
    }
  }
  std::printf("stages:\n");
  StageBreakdown(mesh);
  return 0;
}

int Scaling(int repeats) {
  struct Series {
    const char* mesh;
    int max_subdiv;
  };
  std::printf("%-20s %10s %16s %16s\n", "mesh", "faces", "build wall (ms)", "build CPU (ms)");
  for (const Series& s : {Series{"spot.obj", 4}, Series{"stanford-bunny.obj", 2}}) {
    TriangleMesh mesh = LoadOrDie(s.mesh);
    for (int k = 0; k <= s.max_subdiv; ++k) {
      if (k > 0) mesh = SubdivideMidpoint(mesh);
      if (g_compare) {
        std::printf("%-16s x4^%d %10d\n", s.mesh, k, mesh.num_faces());
        CompareBuilds(mesh, repeats);
        continue;
      }
      MeshHierarchy h;
      const Timing t = TimeBuilds(mesh, repeats, &h);
      std::printf("%-16s x4^%d %10d %16.1f %16.1f\n", s.mesh, k, mesh.num_faces(), 1e3 * t.wall,
                  1e3 * t.cpu);
      PrintLevels(h);
    }
  }
  return 0;
}

int One(const std::string& mesh_name, int subdiv, bool build, bool stages, int repeats) {
  const TriangleMesh mesh = Subdivided(mesh_name, subdiv);
  std::printf("%s x4^%d: %d faces, %d vertices\n", mesh_name.c_str(), subdiv, mesh.num_faces(),
              mesh.num_vertices());
  if (stages) {
    StageBreakdown(mesh);
    return 0;
  }
  if (!build) return 0;
  if (g_compare) {
    CompareBuilds(mesh, repeats);
    return 0;
  }
  MeshHierarchy h;
  const Timing t = TimeBuilds(mesh, repeats, &h);
  std::printf("  build: median %.1f ms wall, %.1f ms CPU over %d runs, ByteSize %.1f MB\n",
              1e3 * t.wall, 1e3 * t.cpu, repeats, h.ByteSize() / 1e6);
  PrintLevels(h);
  return 0;
}

}  // namespace

// Loading alone, as an upload pays it after its bytes have arrived (the server also hashes them).
int Load(const std::vector<std::string>& meshes, int repeats) {
  std::printf("%-20s %10s %8s %10s %10s %10s %10s\n", "mesh", "bytes", "faces", "median ms",
              "min ms", "max ms", "CPU ms");
  for (const std::string& name : meshes) {
    const std::string bytes = graspd::bench::ReadMeshBytesOrDie(name);
    const graspd::MeshFormat format = graspd::MeshFormatFromFileName(name);
    std::vector<double> wall;
    double cpu = 0.0;
    int faces = 0;
    for (int r = 0; r < repeats; ++r) {
      const double cpu_start = ProcessCpuSeconds();
      const Clock::time_point start = Clock::now();
      absl::StatusOr<graspd::LoadedMesh> loaded =
          graspd::LoadMeshFromBytes(bytes, {.format = format});
      wall.push_back(Seconds(start, Clock::now()));
      cpu += ProcessCpuSeconds() - cpu_start;
      if (!loaded.ok()) {
        std::fprintf(stderr, "cannot load %s: %s\n", name.c_str(),
                     std::string(loaded.status().message()).c_str());
        return 1;
      }
      faces = loaded->mesh.num_faces();
    }
    std::printf("%-20s %10zu %8d %10.1f %10.1f %10.1f %10.1f\n", name.c_str(), bytes.size(), faces,
                1e3 * Median(wall), 1e3 * *std::min_element(wall.begin(), wall.end()),
                1e3 * *std::max_element(wall.begin(), wall.end()), 1e3 * cpu / repeats);
  }
  return 0;
}

int main(int argc, char** argv) {
  bool scaling = false, build = true, stages = false, load = false;
  std::string mesh;
  int subdiv = 0, repeats = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--scaling") {
      scaling = true;
    } else if (a == "--stages") {
      stages = true;
    } else if (a == "--load") {
      load = true;
    } else if (a == "--no-build") {
      build = false;
    } else if (a == "--mesh" && i + 1 < argc) {
      mesh = argv[++i];
    } else if (a == "--subdiv" && i + 1 < argc) {
      subdiv = std::atoi(argv[++i]);
    } else if (a == "--repeats" && i + 1 < argc) {
      repeats = std::atoi(argv[++i]);
    } else if (a == "--simplifier" && i + 1 < argc) {
      const std::string v = argv[++i];
      g_compare = v == "compare";
      g_simplifier = -1;
      for (int k = 0; k < kNumSimplifiers; ++k) {
        if (v == kSimplifiers[k].name || g_compare) g_simplifier = g_compare ? 0 : k;
      }
      if (g_simplifier < 0) {
        std::fprintf(stderr, "--simplifier must be edge, cgal, meshopt or compare\n");
        return 2;
      }
    } else {
      std::fprintf(
          stderr,
          "usage: %s [--scaling | --load [--mesh NAME] | --mesh NAME [--subdiv K] "
          "[--no-build | --stages]] [--repeats N] [--simplifier edge|cgal|meshopt|compare]\n",
          argv[0]);
      return 2;
    }
  }
  if (load) {
    const std::vector<std::string> meshes =
        mesh.empty()
            ? std::vector<std::string>{"stanford-bunny.obj", "fandisk.obj", "spot.obj", "homer.obj"}
            : std::vector<std::string>{mesh};
    return Load(meshes, repeats > 0 ? repeats : 7);
  }
  if (!mesh.empty()) return One(mesh, subdiv, build, stages, repeats > 0 ? repeats : 1);
  if (scaling) return Scaling(repeats > 0 ? repeats : 3);
  return Bunny(repeats > 0 ? repeats : 7);
}
