#pragma once
// The few lines `arbormesh mesh` prints at the end of a run (not with -q): trees, elements,
// quality, time and the files written.

#include <string>
#include <vector>

#include "arbormesh/pipeline/mesh_tree.h"

namespace arbormesh::app {

/// @param[in] results  the trees meshed, in order
/// @param[in] seconds  the whole run, reading included
/// @param[in] peak_memory_mib  this process's peak (the mesher processes' is in the report)
/// @param[in] written  every file written, in order
std::string run_summary(const std::vector<pipeline::MeshTreeResult>& results, double seconds, double peak_memory_mib,
                        const std::vector<std::string>& written);

}  // namespace arbormesh::app
