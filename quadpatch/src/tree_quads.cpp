#include "arbormesh/quadpatch/tree_quads.h"

#include <string>

#include "arbormesh/core/error.h"

namespace arbormesh::quadpatch {

TreeQuads assemble_tree_quads(const std::vector<QuadPiece>& pieces, std::size_t num_ports) {
  TreeQuads out;
  QuadMesh& mesh = out.mesh;
  std::vector<std::vector<int>> shared(num_ports);  // global vertex of each port's ring point k
  std::vector<int> uses(num_ports, 0);
  for (std::size_t pi = 0; pi < pieces.size(); ++pi) {
    const QuadPiece& piece = pieces[pi];
    AM_ASSERT(piece.ports.size() == piece.port_rings.size(), "quad piece ports and rings differ");
    std::vector<int> global(piece.mesh.positions.size(), -1);
    for (std::size_t k = 0; k < piece.ports.size(); ++k) {
      const int port = piece.ports[k];
      AM_ASSERT(port >= 0 && static_cast<std::size_t>(port) < num_ports, "port id out of range");
      std::vector<int>& ring = shared[static_cast<std::size_t>(port)];
      const std::vector<int>& own = piece.port_rings[k];
      if (++uses[static_cast<std::size_t>(port)] > 2)
        throw core::MeshingError("quad surface: port " + std::to_string(port) + " is named by more than two pieces");
      if (ring.empty())
        for (int v : own) {
          ring.push_back(static_cast<int>(mesh.positions.size()));
          mesh.positions.push_back(piece.mesh.positions[static_cast<std::size_t>(v)]);
        }
      if (ring.size() != own.size())
        throw core::MeshingError("quad surface: port " + std::to_string(port) + " has " + std::to_string(own.size()) +
                                 " ring points on piece " + std::to_string(pi) + " but " + std::to_string(ring.size()) +
                                 " on its other side");
      for (std::size_t i = 0; i < own.size(); ++i) global[static_cast<std::size_t>(own[i])] = ring[i];
    }
    for (std::size_t v = 0; v < global.size(); ++v)
      if (global[v] < 0) {
        global[v] = static_cast<int>(mesh.positions.size());
        mesh.positions.push_back(piece.mesh.positions[v]);
      }
    const int first = static_cast<int>(mesh.quads.size());
    for (const auto& q : piece.mesh.quads) {
      std::array<int, 4> g{};
      for (std::size_t c = 0; c < 4; ++c) g[c] = global[static_cast<std::size_t>(q[c])];
      mesh.quads.push_back(g);
      mesh.face_tags.push_back(static_cast<int>(pi));
    }
    for (int f : piece.base_faces) out.base_faces.push_back(first + f);
  }
  return out;
}

QuadPiece tube_piece(const skeleton::TreeModel& model, int branch_id, TubeQuads tube) {
  const skeleton::ModelBranch& b = model.branches[static_cast<std::size_t>(branch_id)];
  QuadPiece p;
  p.mesh = std::move(tube.mesh);
  if (b.start_port != model.ground_port) {
    p.ports.push_back(b.start_port);
    p.port_rings.push_back(std::move(tube.start_ring));
  }
  if (b.end_port >= 0) {
    p.ports.push_back(b.end_port);
    p.port_rings.push_back(std::move(tube.end_ring));
  }
  p.base_faces = std::move(tube.base_faces);
  return p;
}

TreeQuads build_tree_quads(const skeleton::TreeModel& model, std::vector<QuadPiece> joints,
                           const branches::BranchOptions& branch, const TubeQuadOptions& options) {
  std::vector<QuadPiece> pieces = std::move(joints);
  for (std::size_t i = 0; i < model.branches.size(); ++i) {
    const int id = static_cast<int>(i);
    pieces.push_back(tube_piece(model, id, build_tube_quads(model, id, branch, options)));
  }
  return assemble_tree_quads(pieces, model.ports.size());
}

}  // namespace arbormesh::quadpatch
