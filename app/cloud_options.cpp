#include "cloud_options.h"

namespace arbormesh::app {

namespace {
const char* kGroup = "Point cloud";
}

void add_cloud_read_options(CLI::App& cmd, pipeline::InputOptions& o) {
  cmd.add_option("--intensity-field", o.cloud_read.intensity_field,
                 "Point clouds: the field holding the intensity: a LAS extra-bytes field, a text column (its "
                 "header name or number from 1) or a PLY property; 'none' for none. Default: LAS intensity, "
                 "a column/property named intensity (else scalar_*), a headerless text file's 4th column. An "
                 "intensity equal at every point is dropped (sparsity alone is used then)")
      ->group(kGroup);
  cmd.add_flag("--tolerate-bad-bounds", o.cloud_read.tolerate_bad_bounds,
               "LAS points outside the header's bounds: a warning (the points' own bounds are used) instead of "
               "an error")
      ->group(kGroup);
}

void add_cloud_options(CLI::App& cmd, pipeline::InputOptions& o) {
  add_cloud_read_options(cmd, o);
  skeleton::CloudSkeletonOptions& s = o.cloud_skeleton;
  cmd.add_option("--neighbours", s.neighbours,
                 "Point clouds: k of the k-nearest-neighbour graph of every stage (paper §3.2: 6 to 12)")
      ->check(CLI::Range(6, 12))
      ->group(kGroup);
  cmd.add_option("--bin-size", s.bin_fraction,
                 "Point clouds: width of the distance-to-root bins of the connectivity stage, as a fraction of "
                 "the tree's height (paper §3.3: 0.01-0.02)")
      ->check(CLI::Range(0.005, 0.05))
      ->group(kGroup);
  cmd.add_option("--trunk-sample", s.trunk_sample_fraction,
                 "Point clouds: share of the tree's height above its base sampled for the intensity and sparsity "
                 "limits (paper §3.1: 0.2), weighted towards the base")
      ->check(CLI::Range(0.05, 0.5))
      ->group(kGroup);
  cmd.add_option("--sigma-factor", s.sigma_factor,
                 "Point clouds: the limits sit at mean +/- this many standard deviations of the trunk sample "
                 "(paper §3.1: 2)")
      ->check(CLI::Range(0.5, 5.0))
      ->group(kGroup);
  cmd.add_option("--ground-tolerance", s.ground_tolerance,
                 "Point clouds: points lower than this above the local ground are ground and dropped, cloud unit")
      ->check(CLI::Range(0.0, 10.0))
      ->group(kGroup);
  cmd.add_option("--max-edge", s.max_edge,
                 "Point clouds: longest neighbour-graph edge, cloud unit (0: 6 x the median distance to the k-th "
                 "neighbour); points linked to no trunk through such edges are dropped")
      ->check(CLI::Range(0.0, 100.0))
      ->group(kGroup);
  cmd.add_option("--min-tree-points", s.min_tree_points,
                 "Point clouds: trees with fewer wood points are not skeletonized")
      ->check(CLI::Range(1, 100000000))
      ->group(kGroup);
}

}  // namespace arbormesh::app
