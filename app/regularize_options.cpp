#include "regularize_options.h"

namespace arbormesh::app {

void add_regularize_options(CLI::App& cmd, RegularizeCli& o) {
  const char* g = "Skeleton regularization (each step reports what it changed)";
  auto& r = o.options;
  cmd.add_flag("--no-regularize", o.off, "Mesh the skeleton exactly as read: no step below")->group(g);
  cmd.add_option("--min-radius", r.min_radius, "Prune branches thinner than this (input units; default 0: keep all)")
      ->check(CLI::NonNegativeNumber)
      ->group(g);
  cmd.add_flag("--taper", r.taper, "Keep radii tapered along branches instead of one radius per branch")->group(g);
  cmd.add_option("--merge-fraction", r.merge_fraction,
                 "Merge nodes closer to their parent than this x their radius (0: off)")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str()
      ->group(g);
  cmd.add_option("--max-bend", r.max_bend_deg, "Remove branch nodes where the centre line turns more (degrees)")
      ->check(CLI::Range(1.0, 180.0))
      ->capture_default_str()
      ->group(g);
  cmd.add_option("--max-joint-angle", r.max_joint_angle_deg,
                 "Prune child branches turning back more than this at their joint (degrees)")
      ->check(CLI::Range(1.0, 180.0))
      ->capture_default_str()
      ->group(g);
  cmd.add_option("--da-vinci-tolerance", r.da_vinci_tolerance,
                 "Scale children whose summed cross-section exceeds the parent's by more than this fraction "
                 "(negative: off)")
      ->capture_default_str()
      ->group(g);
}

}  // namespace arbormesh::app
