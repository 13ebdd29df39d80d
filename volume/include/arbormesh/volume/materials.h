#pragma once
/// @file materials.h
/// Wood materials of an exported mesh: orthotropic elastic constants in the fibre frame (L along
/// the branch, R radial, T tangential around it) and the rule file that gives each piece its
/// material (`arbormesh mesh --materials rules.json`).
///
/// The rule file (JSON: "materials", orthotropic or isotropic E/nu; "rules", the first whose
/// every condition on kind, branch order, radius or an input attribute holds; "default", where
/// "green_wood" names default_green_wood()) is described with an example in
/// docs/user-guide.md, "Materials". Every key is checked, an unknown one is an error.
/// Constants are written as given: use one consistent unit system with the mesh's lengths
/// (SI: m, Pa, kg/m^3).

#include <string>
#include <utility>
#include <vector>

#include "arbormesh/core/piece.h"

namespace arbormesh::volume {

/// Orthotropic elastic constants in the fibre frame (L, R, T) and density.
struct Material {
  std::string name;
  double E_L = 0, E_R = 0, E_T = 0;           ///< Young's moduli, Pa (or the deck's stress unit)
  double nu_LR = 0, nu_LT = 0, nu_RT = 0;     ///< Poisson's ratios nu_ij = -strain_j / strain_i, stress along i
  double G_LR = 0, G_LT = 0, G_RT = 0;        ///< shear moduli, same unit as E
  double density = 0;                         ///< kg/m^3 (or the deck's mass / length^3)
};

/// The default material: green black walnut after the USDA Wood Handbook (FPL-GTR-190, 2010):
/// E_L = 9.8 GPa (green MOE, Table 5-3a), elastic ratios E_T/E_L 0.056, E_R/E_L 0.106,
/// G_LR/E_L 0.085, G_LT/E_L 0.062, G_RT/E_L 0.021 (Table 5-1) and Poisson's ratios nu_LR 0.495,
/// nu_LT 0.632, nu_RT 0.718 (Table 5-2); density 920 kg/m^3 = green specific gravity 0.51 x
/// (1 + 0.81 green moisture content, the mean of heartwood 90% and sapwood 73%, Table 4-1).
Material default_green_wood();

/// Checks that the constants are positive and the compliance matrix positive definite.
/// @returns an empty string when valid, else what is wrong
std::string validate_material(const Material& material);

/// What a rule tests of a piece.
struct PieceFacts {
  core::PieceKind kind = core::PieceKind::branch;
  int branch_order = 0;
  double radius = 0.0;
  /// Input attributes (name, value) of the piece's skeleton nodes: for each attribute, the
  /// first non-empty value along the piece.
  std::vector<std::pair<std::string, std::string>> attributes;
};

/// One rule of a rule file; an unset condition always holds.
struct MaterialRule {
  int material = -1;  ///< index into MaterialRules::materials
  std::vector<core::PieceKind> kinds;
  bool has_order = false;
  int order_min = 0, order_max = 0;
  bool has_radius = false;
  double radius_min = 0, radius_max = 0;
  std::string attribute;      ///< empty: no attribute condition
  bool attribute_is_text = true;
  std::string equals;         ///< when attribute_is_text
  double value_min = 0, value_max = 0;  ///< otherwise
  bool matches(const PieceFacts& piece) const;
};

struct MaterialRules {
  std::string source;  ///< the file read, for messages
  std::vector<Material> materials;
  std::vector<MaterialRule> rules;
  int default_material = -1;  ///< -1: a piece no rule matches is an error
};

/// Reads and checks a rule file (format above).
/// @throws core::InputError naming the file and what is wrong (syntax, unknown key, missing or
///         non-positive constant, unknown material name, ...)
MaterialRules read_material_rules(const std::string& path);

/// The material of every piece and whether it came from a rule file.
struct MaterialAssignment {
  std::vector<Material> materials;  ///< only the materials in use, in first-use order
  std::vector<int> piece_material;  ///< per piece, index into materials
  bool from_rules = false;          ///< physical volumes per material instead of per piece
};

/// Every piece gets default_green_wood(); from_rules = false.
MaterialAssignment default_materials(std::size_t n_pieces);

/// Applies the rules to each piece.
/// @param[in] names  piece names, for the message when no rule matches
/// @throws core::InputError naming the rule file and the piece when no rule and no default applies
MaterialAssignment assign_materials(const MaterialRules& rules, const std::vector<PieceFacts>& pieces,
                                    const std::vector<std::string>& names);

}  // namespace arbormesh::volume
