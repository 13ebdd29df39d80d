// Joints per second: builds every joint surface of a tree file (default: walnut.mtg) at default
// sizing, with the model `arbormesh mesh` builds by default (regularized skeleton, colliding
// branches pruned), once on one thread and once with oneTBB on all threads, and prints joints
// per second, triangle counts and where the time goes (CGAL skin, openings, remeshing).
// Usage: arbormesh_bench_joints [FILE] [MAX_JOINTS]
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "arbormesh/joints/skin_joint.h"
#include "arbormesh/joints/surface_checks.h"
#include "arbormesh/pipeline/mesh_tree.h"
#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/skeleton/tree_model.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Run {
  double seconds = 0.0;
  std::size_t triangles = 0, largest = 0;
  int failed = 0;
  int retried = 0;  ///< joints that needed more than the first remeshing route
  int handles = 0;  ///< joints whose surface has genus > 0
  int unsnapped = 0;  ///< joints kept on the reference mesh (snapping onto the skin failed the check)
  long long exact = 0, inexact = 0;  ///< vertices snapped onto the exact skin, and not
  std::uint64_t checksum = 0;  ///< of every joint's positions (bits) and triangles, in joint order
  double skin = 0.0, opening = 0.0, remesh = 0.0;  ///< summed over joints (thread seconds)
  std::vector<double> joint_seconds;                ///< per joint, wall time of its build
  std::vector<arbormesh::joints::JointSurfaceInfo> info;
  std::vector<std::size_t> faces;
  /// Triangle quality over all joints: the smallest angle (degrees), triangles under 20 and
  /// 30 degrees, and the mean of each triangle's smallest angle.
  double min_angle = 180.0, mean_min_angle = 0.0;
  std::size_t below20 = 0, below30 = 0;
};

/// FNV-1a over the bytes of a joint surface: equal checksums mean bit-identical surfaces.
std::uint64_t fnv1a(const arbormesh::core::SurfaceMesh& m) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  };
  for (const auto& x : m.positions) mix(x.data(), 3 * sizeof(double));
  for (const auto& t : m.triangles) mix(t.data(), sizeof(t));
  return h;
}

Run run(const arbormesh::skeleton::TreeModel& model, int count, bool parallel) {
  std::vector<std::size_t> faces(static_cast<std::size_t>(count), 0);
  std::vector<char> failed(static_cast<std::size_t>(count), 0);
  std::vector<std::uint64_t> sums(static_cast<std::size_t>(count), 0);
  std::vector<std::vector<double>> angles(static_cast<std::size_t>(count));
  std::vector<arbormesh::joints::JointSurfaceInfo> info(static_cast<std::size_t>(count));
  std::vector<double> seconds(static_cast<std::size_t>(count), 0.0);
  auto one = [&](int j) {
    const auto start = Clock::now();
    try {
      const arbormesh::core::SurfaceMesh m =
          arbormesh::joints::build_joint_surface(model, j, {}, &info[static_cast<std::size_t>(j)]).mesh;
      faces[static_cast<std::size_t>(j)] = m.triangles.size();
      sums[static_cast<std::size_t>(j)] = fnv1a(m);
      angles[static_cast<std::size_t>(j)] = arbormesh::joints::smallest_angles_deg(m);
    } catch (const std::exception&) {
      failed[static_cast<std::size_t>(j)] = 1;
    }
    seconds[static_cast<std::size_t>(j)] = std::chrono::duration<double>(Clock::now() - start).count();
  };
  const auto t0 = Clock::now();
  if (parallel)
    tbb::parallel_for(0, count, one);
  else
    for (int j = 0; j < count; ++j) one(j);
  Run r;
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  for (int j = 0; j < count; ++j) {
    r.triangles += faces[static_cast<std::size_t>(j)];
    r.largest = std::max(r.largest, faces[static_cast<std::size_t>(j)]);
    r.failed += failed[static_cast<std::size_t>(j)];
    r.retried += info[static_cast<std::size_t>(j)].routes > 1 ? 1 : 0;
    r.handles += info[static_cast<std::size_t>(j)].genus > 0 ? 1 : 0;
    r.unsnapped += info[static_cast<std::size_t>(j)].exact_vertices == 0 ? 1 : 0;
    r.exact += info[static_cast<std::size_t>(j)].exact_vertices;
    r.inexact += info[static_cast<std::size_t>(j)].inexact_vertices;
    r.checksum = r.checksum * 1099511628211ull ^ sums[static_cast<std::size_t>(j)];
    r.skin += info[static_cast<std::size_t>(j)].seconds_skin;
    r.opening += info[static_cast<std::size_t>(j)].seconds_opening;
    r.remesh += info[static_cast<std::size_t>(j)].seconds_remesh;
    for (const double a : angles[static_cast<std::size_t>(j)]) {
      r.min_angle = std::min(r.min_angle, a);
      r.mean_min_angle += a;
      r.below20 += a < 20.0 ? 1 : 0;
      r.below30 += a < 30.0 ? 1 : 0;
    }
  }
  if (r.triangles > 0) r.mean_min_angle /= static_cast<double>(r.triangles);
  r.joint_seconds = std::move(seconds);
  r.info = std::move(info);
  r.faces = std::move(faces);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : std::string(ARBORMESH_SHARED_DATA_DIR) + "/mtg/walnut.mtg";
  try {
    const auto trees = arbormesh::skeleton::read_trees(path);
    // The model exactly as `arbormesh mesh` prepares it with the default options.
    const arbormesh::skeleton::TreeModel model = arbormesh::pipeline::prepare_tree(trees.at(0), {}).model;
    int count = static_cast<int>(model.joints.size());
    if (argc > 2) count = std::min(count, std::stoi(argv[2]));
    std::printf("%s: %d joints (of %zu)\n", path.c_str(), count, model.joints.size());
    const Run serial = run(model, count, false);
    std::printf("1 thread : %.2f s, %.1f joints/s, %zu triangles (%.0f per joint, largest %zu), %d failed, "
                "checksum %016llx\n",
                serial.seconds, count / serial.seconds, serial.triangles,
                static_cast<double>(serial.triangles) / std::max(count, 1), serial.largest, serial.failed,
                static_cast<unsigned long long>(serial.checksum));
    std::printf("  stages (1 thread): skin %.2f s, openings %.2f s, remeshing %.2f s, other %.2f s; "
                "%d joints needed a second route or a finer skin; %d have handles (genus > 0)\n"
                "  vertices on the exact skin: %lld, left on the reference mesh: %lld (%d joints kept unsnapped)\n",
                serial.skin, serial.opening, serial.remesh, serial.seconds - serial.skin - serial.opening - serial.remesh,
                serial.retried, serial.handles, serial.exact, serial.inexact, serial.unsnapped);
    std::printf("  triangles' smallest angles: min %.2f deg, mean %.2f deg, %zu under 20 deg, %zu under 30 deg\n",
                serial.min_angle, serial.mean_min_angle, serial.below20, serial.below30);
    // The slowest joints: where the time goes on trees with a few large joints.
    std::vector<int> order(static_cast<std::size_t>(count));
    for (int j = 0; j < count; ++j) order[static_cast<std::size_t>(j)] = j;
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      return serial.joint_seconds[static_cast<std::size_t>(a)] > serial.joint_seconds[static_cast<std::size_t>(b)];
    });
    std::printf("  slowest joints (1 thread): id, seconds (skin, openings, remeshing), balls, reference -> output triangles\n");
    double top = 0.0;
    for (std::size_t k = 0; k < std::min<std::size_t>(5, order.size()); ++k) {
      const auto j = static_cast<std::size_t>(order[k]);
      const auto& in = serial.info[j];
      top += serial.joint_seconds[j];
      std::printf("    %5d  %6.2f s (%.2f, %.2f, %.2f)  %5d balls  %6d -> %6zu\n", order[k], serial.joint_seconds[j], in.seconds_skin,
                  in.seconds_opening, in.seconds_remesh, in.balls, in.skin_triangles, serial.faces[j]);
    }
    std::printf("    these 5: %.1f%% of the 1-thread time\n", 100.0 * top / serial.seconds);
    double retried = 0.0;
    std::string ids;
    for (int j = 0; j < count; ++j)
      if (serial.info[static_cast<std::size_t>(j)].routes > 1 || serial.info[static_cast<std::size_t>(j)].skin_attempts > 1) {
        retried += serial.joint_seconds[static_cast<std::size_t>(j)];
        const auto& in = serial.info[static_cast<std::size_t>(j)];
        ids += " " + std::to_string(j) + " (" + std::to_string(in.routes) + " routes, " + std::to_string(in.skin_attempts) +
               " skins" + (in.cgal_skins ? ", " + std::to_string(in.cgal_skins) + " by CGAL" : std::string()) + ")";
      }
    std::printf("  joints retried (second route, finer skin or perturbed balls):%s; %.1f%% of the 1-thread time\n",
                ids.empty() ? " none" : ids.c_str(), 100.0 * retried / serial.seconds);
    int skins = 0, cgal_skins = 0;
    for (const auto& in : serial.info) {
      skins += in.skin_attempts;
      cgal_skins += in.cgal_skins;
    }
    std::printf("  skin complexes built: %d, of them by CGAL's Skin_surface_3: %d\n", skins, cgal_skins);
    const int threads = tbb::this_task_arena::max_concurrency();
    const Run par = run(model, count, true);
    std::printf("%d threads: %.2f s, %.1f joints/s, %zu triangles, %d failed%s\n", threads, par.seconds,
                count / par.seconds, par.triangles, par.failed,
                par.checksum == serial.checksum ? " (bit-identical to 1 thread)" : " (DIFFERS from 1 thread)");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_joints: %s\n", e.what());
    return 1;
  }
  return 0;
}
