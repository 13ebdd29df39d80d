#include "sidecar.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "arbormesh/core/error.h"

namespace arbormesh::pipeline {

nlohmann::json sidecar_json(const skeleton::Tree& tree, const skeleton::TreeModel& model,
                            const std::vector<core::Piece>& pieces, const Provenance& provenance) {
  nlohmann::json j;
  j["format"] = "arbormesh parts 1";
  // What made this mesh: `arbormesh mesh INPUT --config THIS.parts.json` makes it again.
  if (!provenance.version.empty()) j["arbormesh_version"] = provenance.version;
  if (!provenance.configuration_json.empty()) j["configuration"] = nlohmann::json::parse(provenance.configuration_json);
  j["input"] = tree.source_file;
  j["tree"] = tree.name;
  j["unit"] = tree.unit;
  j["attribute_names"] = tree.attribute_names;
  j["element_fibre"] =
      "every element carries its own fibre direction (element data 'fibre' of the .msh and .vtu, its row of "
      "*DISTRIBUTION FIBRE_FRAMES in the .inp): the tube's swept centre-line tangent in branches, a blend of the "
      "nearest branch axes in joints; a piece's 'fibre' below is one representative direction";
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const core::Piece& p = pieces[i];
    nlohmann::json e;
    e["name"] = p.name;
    e["part_id"] = i;
    e["physical_tag"] = i + 1;
    e["kind"] = core::piece_kind_name(p.kind);
    e["model_id"] = p.id;
    e["branch_order"] = p.branch_order;
    e["radius"] = p.radius;
    e["fibre"] = {p.fibre.x(), p.fibre.y(), p.fibre.z()};
    nlohmann::json ports = nlohmann::json::array();
    for (int id : p.ports) {
      const core::Port& port = model.ports[static_cast<std::size_t>(id)];
      ports.push_back({{"id", id},
                       {"centre", {port.centre.x(), port.centre.y(), port.centre.z()}},
                       {"axis", {port.axis.x(), port.axis.y(), port.axis.z()}},
                       {"radius", port.radius},
                       {"segments", port.ring.size()},
                       {"joint", port.joint},
                       {"branch", port.branch}});
    }
    e["ports"] = ports;
    nlohmann::json nodes = nlohmann::json::array();
    for (int n : p.skeleton_nodes) {
      const skeleton::Node& node = tree.nodes[static_cast<std::size_t>(n)];
      nlohmann::json nj = {{"index", n},
                           {"label", node.source.label},
                           {"line", node.source.line},
                           {"position", {node.position.x(), node.position.y(), node.position.z()}},
                           {"radius", node.radius}};
      nlohmann::json attrs = nlohmann::json::object();
      for (std::size_t a = 0; a < tree.attribute_names.size() && a < node.attributes.size(); ++a)
        if (!node.attributes[a].empty()) attrs[tree.attribute_names[a]] = node.attributes[a];
      if (!attrs.empty()) nj["attributes"] = attrs;
      nodes.push_back(std::move(nj));
    }
    e["skeleton_nodes"] = nodes;
    list.push_back(std::move(e));
  }
  j["pieces"] = list;
  return j;
}

}  // namespace arbormesh::pipeline
