// OpenAlea MTG reader: the grammar as written in the wild (inline files, one feature per test)
// and every real file of ../shared/data/mtg.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/formats.h"
#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/skeleton/validate.h"
#include "checks.h"
#include "test_helpers.h"
#include "text_file.h"

namespace arbormesh::skeleton {
namespace {

using arbormesh::test::input_error;

namespace fs = std::filesystem;


// '|' stands for a tab, so the inline files stay readable.
std::string tabs(std::string s) {
  for (char& c : s)
    if (c == '|') c = '\t';
  return s;
}

// Classes P (plant), U (growth unit), E (internode); features XX YY ZZ TopDia, whose values
// start at tab field 5. `extra_features` adds "NAME|TYPE" rows and header columns.
std::string header(const std::vector<std::string>& extra_features = {}) {
  std::string h =
      "CODE:|FORM-A\n"
      "\n"
      "CLASSES:\n"
      "SYMBOL|SCALE|DECOMPOSITION|INDEXATION|DEFINITION\n"
      "$|0|FREE|FREE|IMPLICIT\n"
      "P|1|FREE|FREE|EXPLICIT\n"
      "U|2|FREE|FREE|EXPLICIT\n"
      "E|3|FREE|FREE|EXPLICIT\n"
      "\n"
      "DESCRIPTION:\n"
      "LEFT|RIGHT|RELTYPE|MAX\n"
      "E|E|<|1\n"
      "E|E|+|?\n"
      "\n"
      "FEATURES:\n"
      "NAME|TYPE\n"
      "XX|REAL\n"
      "YY|REAL\n"
      "ZZ|REAL\n"
      "TopDia|REAL\n";
  std::string columns = "XX|YY|ZZ|TopDia";
  for (const auto& f : extra_features) {
    h += f + "\n";
    columns += "|" + f.substr(0, f.find('|'));
  }
  h += "\nMTG:\nENTITY-CODE|||||" + columns + "\n";
  return tabs(h);
}

// One code line: `depth` tabs, the code, padding up to field 5, then the values.
std::string code(int depth, const std::string& entity, const std::string& values = "") {
  return std::string(static_cast<std::size_t>(depth), '\t') + entity +
         std::string(static_cast<std::size_t>(5 - depth), '\t') + tabs(values) + "\n";
}

// The line number of the first code line of a file made by header().
long first_code_line(const std::vector<std::string>& extra = {}) {
  const std::string h = header(extra);
  return static_cast<long>(std::count(h.begin(), h.end(), '\n')) + 1;
}

ReadOptions no_merge() {
  ReadOptions o;
  o.merge_coincident = false;
  return o;
}

std::vector<Tree> read(const std::string& text, const ReadOptions& options = no_merge()) {
  auto trees = read_mtg(text, "inline.mtg", options);
  for (const Tree& t : trees) check_tree_invariants(t);
  return trees;
}

Tree read_one(const std::string& text, const ReadOptions& options = no_merge()) {
  auto trees = read(text, options);
  EXPECT_EQ(trees.size(), 1u);
  return trees.empty() ? Tree{} : trees.front();
}


std::string read_error(const std::string& text, const ReadOptions& options = no_merge()) {
  return input_error([&] { read_mtg(text, "inline.mtg", options); });
}

int find(const Tree& t, const std::string& label) {
  for (std::size_t i = 0; i < t.nodes.size(); ++i)
    if (t.nodes[i].source.label == label) return static_cast<int>(i);
  ADD_FAILURE() << "no node " << label;
  return -1;
}

const Node& node(const Tree& t, const std::string& label) {
  static const Node none;
  const int i = find(t, label);
  return i < 0 ? none : t.nodes[static_cast<std::size_t>(i)];
}

std::string parent_of(const Tree& t, const std::string& label) {
  const int i = find(t, label);
  if (i < 0) return "<missing>";
  const int p = t.nodes[static_cast<std::size_t>(i)].parent;
  return p < 0 ? "<root>" : t.nodes[static_cast<std::size_t>(p)].source.label;
}

bool has_warning(const Tree& t, const std::string& needle) {
  for (const auto& w : t.warnings)
    if (w.find(needle) != std::string::npos) return true;
  return false;
}

// ----- basic structure ------------------------------------------------------------------------

TEST(MtgReader, ReadsAChainWithValuesAttributesAndSources) {
  const std::string text =
      header() + code(0, "/P1/U1/E1", "0|0|1|10") + code(0, "^<E2", "0|1|2|8") + code(0, "^<E3", "1|1|3|6");
  const Tree t = read_one(text);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t.name, "P1");
  EXPECT_EQ(t.unit, "");
  EXPECT_EQ(t.attribute_names, (std::vector<std::string>{"XX", "YY", "ZZ", "TopDia"}));
  const Node& root = t.nodes[static_cast<std::size_t>(t.root)];
  EXPECT_EQ(root.source.label, "P1/U1/E1");
  EXPECT_EQ(root.source.line, first_code_line());
  EXPECT_EQ(root.position, Eigen::Vector3d(0, 0, 1));
  EXPECT_DOUBLE_EQ(root.radius, 5.0);  // TopDia is a diameter; a node's radius is its top radius
  EXPECT_EQ(parent_of(t, "P1/U1/E3"), "P1/U1/E2");
  EXPECT_EQ(node(t, "P1/U1/E3").attributes, (std::vector<std::string>{"1", "1", "3", "6"}));
  EXPECT_EQ(node(t, "P1/U1/E3").source.line, first_code_line() + 2);
}

TEST(MtgReader, RangeCreatesEveryEntityAndGivesTheValuesToTheLast) {
  const std::string text = header() + code(0, "/P1/U1/E1", "0|0|0|4") + code(0, "^<E2<<E5", "0|0|4|4");
  const Tree t = read_one(text);
  ASSERT_EQ(t.size(), 5u);
  // E2..E4 carry no coordinates: placed evenly between E1 and E5.
  EXPECT_EQ(node(t, "P1/U1/E3").position, Eigen::Vector3d(0, 0, 2));
  EXPECT_EQ(parent_of(t, "P1/U1/E5"), "P1/U1/E4");
  EXPECT_EQ(node(t, "P1/U1/E4").attributes[2], "");
  EXPECT_EQ(node(t, "P1/U1/E5").attributes[2], "4");
}

TEST(MtgReader, RangeInTheMiddleOfAChain) {
  // monopodial_plant.mtg: `^<U2/E6<<E8`.
  const std::string text = header() + code(0, "/P1/U1/E5", "0|0|5|4") + code(0, "^<U2/E6<<E8", "0|0|8|4");
  const Tree t = read_one(text);
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(parent_of(t, "P1/U2/E6"), "P1/U1/E5");
  EXPECT_EQ(parent_of(t, "P1/U2/E8"), "P1/U2/E7");
  EXPECT_EQ(node(t, "P1/U2/E7").position, Eigen::Vector3d(0, 0, 7));
}

TEST(MtgReader, AbsurdRangeIsRejectedWithItsLine) {
  const std::string text =
      header() + code(0, "/P1/U1/E1", "0|0|0|4") + code(0, "^<E2<<E999999999", "0|0|4|4");
  const std::string msg = read_error(text);
  EXPECT_CONTAINS(msg, "inline.mtg:" + std::to_string(first_code_line() + 1) + ":");
  EXPECT_CONTAINS(msg, "would create");
}

TEST(MtgReader, RangeThatGoesDownOrChangesClassIsRejected) {
  EXPECT_CONTAINS(read_error(header() + code(0, "/P1/U1/E5<<E3", "0|0|0|4")), "does not go up");
  EXPECT_CONTAINS(read_error(header() + code(0, "/P1/U1/E5<<U7", "0|0|0|4")),
                  "must follow an entity of class 'U'");
  EXPECT_CONTAINS(read_error(header() + code(0, "/P1/U1/E<<E7", "0|0|0|4")), "numbered labels");
}

// ----- nesting --------------------------------------------------------------------------------

TEST(MtgReader, IndentationOpensBranchesAndCaretContinues) {
  const std::string text = header() + code(0, "/P1/U1/E1", "0|0|1|4") + code(0, "^<E2", "0|0|2|4") +
                           code(1, "+U2/E1", "1|0|2|2") + code(1, "^<E2", "2|0|2|2") +
                           code(1, "+U3/E1", "0|1|2|2") +  // a sibling: `+` without `^`
                           code(0, "^<E3", "0|0|3|4");
  const Tree t = read_one(text);
  ASSERT_EQ(t.size(), 6u);
  EXPECT_EQ(parent_of(t, "P1/U2/E1"), "P1/U1/E2");
  EXPECT_EQ(parent_of(t, "P1/U2/E2"), "P1/U2/E1");
  EXPECT_EQ(parent_of(t, "P1/U3/E1"), "P1/U1/E2");
  EXPECT_EQ(parent_of(t, "P1/U1/E3"), "P1/U1/E2");
  const Node& e2 = node(t, "P1/U1/E2");
  EXPECT_EQ(e2.children.size(), 3u);
}

TEST(MtgReader, AfterABranchOfACoarseEntityTheAxisContinuesFromTheFinest) {
  // reconstructed_appletree.mtg: `^+B31` (coarse, no values), its components one tab deeper,
  // then `^<S4` at the first depth follows S3, not B31.
  const std::string text = header() + code(0, "/P1/U1/E1", "0|0|1|4") + code(0, "^<E2", "0|0|2|4") +
                           code(0, "^+U2") + code(1, "/E1", "1|0|2|2") + code(1, "^<E2", "2|0|2|2") +
                           code(0, "^<E3", "0|0|3|4");
  const Tree t = read_one(text);
  EXPECT_EQ(parent_of(t, "P1/U2/E1"), "P1/U1/E2");
  EXPECT_EQ(parent_of(t, "P1/U1/E3"), "P1/U1/E2");
}

TEST(MtgReader, ChangingScaleMidChainLinksTheFinestEntities) {
  // agraf.mtg: `+D94/E1` is borne by the last E; `^<B95` (no E of its own yet) follows D94, and
  // the E1 of B95 written on the next line follows the E1 of D94.
  const std::string text = header() + code(0, "/P1/U1/E1<<E3", "0|0|3|4") + code(1, "+U2/E1", "1|0|3|2") +
                           code(1, "^<U3") + code(1, "^/E1", "2|0|3|2");
  const Tree t = read_one(text);
  EXPECT_EQ(parent_of(t, "P1/U2/E1"), "P1/U1/E3");
  EXPECT_EQ(parent_of(t, "P1/U3/E1"), "P1/U2/E1");
}

TEST(MtgReader, ComponentOfAFollowingComplexFollowsTheLastComponentOfItsPredecessor) {
  // `/P1/U1` alone, its E on deeper lines, then `^<U2` and `^/E1`: E1 of U2 follows the last E
  // of U1 (PlantFrame's rule), rather than starting a separate tree.
  const std::string text = header() + code(0, "/P1/U1") + code(1, "/E1", "0|0|1|4") +
                           code(1, "^<E2", "0|0|2|4") + code(0, "^<U2") + code(0, "^/E1", "0|0|3|4");
  const Tree t = read_one(text);
  EXPECT_EQ(parent_of(t, "P1/U2/E1"), "P1/U1/E2");
}

// The header with class `symbol` decomposing `decomposition` instead of FREE.
std::string header_decomposing(const std::string& symbol, const std::string& decomposition) {
  std::string h = header();
  const std::string row = symbol + "\t" + (symbol == "P" ? "1" : symbol == "U" ? "2" : "3") + "\tFREE";
  const auto at = h.find(row);
  EXPECT_NE(at, std::string::npos);
  h.replace(at, row.size(), row.substr(0, row.size() - 4) + decomposition);
  return h;
}

std::string warning_with(const Tree& t, const std::string& needle) {
  for (const auto& w : t.warnings)
    if (w.find(needle) != std::string::npos) return w;
  return "<no warning with '" + needle + "'>";
}

TEST(MtgReader, FurtherComponentsOfALinearComplexContinueItsChain) {
  // mappleT_1995_06_11.mtg: G (<-LINEAR) holds M1..M20, then `^/M1` starts a second chain of
  // Ms in the same G. MTG's DECOMPOSITION says the components of a <-LINEAR complex form one
  // `<` chain: the second chain follows the end of the first, and so on for a third.
  const std::string body = code(0, "/P1/U1/E1", "0|0|1|4") + code(0, "^<E2", "0|0|2|4") +
                           code(0, "^/E3", "0|0|3|4") + code(0, "^<E4", "0|0|4|4") +
                           code(0, "^/E5", "0|0|5|4") + code(0, "^<U2") + code(0, "^/E1", "0|0|6|4");
  for (const char* decomposition : {"<-LINEAR", "LINEAR", "PURELINEAR", "CONNECTED", "+-LINEAR"}) {
    SCOPED_TRACE(decomposition);
    const Tree t = read_one(header_decomposing("U", decomposition) + body);
    ASSERT_EQ(t.size(), 6u);
    EXPECT_EQ(parent_of(t, "P1/U1/E3"), "P1/U1/E2");
    EXPECT_EQ(parent_of(t, "P1/U1/E4"), "P1/U1/E3");
    EXPECT_EQ(parent_of(t, "P1/U1/E5"), "P1/U1/E4");
    // U2 follows U1: its first component follows the last of all of U1's chains.
    EXPECT_EQ(parent_of(t, "P1/U2/E1"), "P1/U1/E5");
    EXPECT_CONTAINS(
        warning_with(t, "linked after"),
        "inline.mtg: 2 component(s) written with '/' into a complex that already had components linked "
        "after the last of them, as the complex's DECOMPOSITION requires: first 'P1/U1/E3' (line " +
            std::to_string(first_code_line() + 2) + ") after 'P1/U1/E2' (line " +
            std::to_string(first_code_line() + 1) + ") in 'P1/U1', whose class 'U' decomposes " +
            decomposition);
  }
  // The same for a coarser further component: U2 written with '/' into a LINEAR P after U1.
  const Tree t = read_one(header_decomposing("P", "LINEAR") + code(0, "/P1/U1/E1", "0|0|1|4") +
                          code(0, "^<E2", "0|0|2|4") + code(0, "/U2/E1", "0|0|3|4"));
  EXPECT_EQ(parent_of(t, "P1/U2/E1"), "P1/U1/E2");
}

TEST(MtgReader, APlantThatStillSplitsSaysWhyNamingTheEntities) {
  const long first = first_code_line();
  {
    // U decomposes FREE: its second chain of Es is a separate part.
    const auto trees = read(header() + code(0, "/P1/U1/E1", "0|0|1|4") + code(0, "^<E2", "0|0|2|4") +
                            code(0, "^/E3", "0|0|3|4") + code(0, "^<E4", "0|0|4|4"));
    ASSERT_EQ(trees.size(), 2u);
    EXPECT_EQ(trees[1].name, "P1 (2)");
    const std::string expected =
        "inline.mtg:" + std::to_string(first + 2) +
        ": plant 'P1' splits into 2 trees at scale 3: 'P1 (2)' starts at 'P1/U1/E3', which is not linked to "
        "anything before it: it (line " +
        std::to_string(first + 2) +
        ") is written with '/' as a further component of 'P1/U1' after its first, 'P1/U1/E1', without "
        "following "
        "('<') or branching from ('+') one of them, and class 'U' decomposes FREE, which allows separate "
        "parts";
    EXPECT_EQ(warning_with(trees[0], "splits into"), expected);
    EXPECT_EQ(warning_with(trees[1], "splits into"), expected);
  }
  {
    // A whole further U in a FREE P: the message names the U, not its first E.
    const auto trees = read(header() + code(0, "/P1/U1/E1", "0|0|1|4") + code(0, "^<E2", "0|0|2|4") +
                            code(0, "/U2/E1", "0|0|3|4"));
    ASSERT_EQ(trees.size(), 2u);
    EXPECT_CONTAINS(
        warning_with(trees[0], "splits into"),
        "'P1 (2)' starts at 'P1/U2/E1', which is not linked to anything before it: 'P1/U2' (line " +
            std::to_string(first + 2) +
            ") is written with '/' as a further component of 'P1' after its first, 'P1/U1'");
  }
  {
    // E1 has no coordinates and nothing before it: E2, which follows it, starts a second tree.
    const auto trees =
        read(header() + code(0, "/P1/U1/E1") + code(1, "+U2/E1", "1|0|1|2") + code(0, "^<E2", "0|0|2|4"));
    ASSERT_EQ(trees.size(), 2u);
    EXPECT_CONTAINS(warning_with(trees[0], "splits into"),
                    "'P1 (2)' starts at 'P1/U1/E2', which hangs from 'P1/U1/E1' (line " +
                        std::to_string(first) +
                        "), but neither it nor what it hangs from down to 'P1/U1/E1' has coordinates");
  }
  {
    // Eight parts: the first five after the plant's first are described, the rest counted.
    std::string text = header() + code(0, "/P1/U1/E1", "0|0|1|4");
    for (int k = 2; k <= 8; ++k)
      text += code(0, "^/E" + std::to_string(k), "0|0|" + std::to_string(k) + "|4");
    const auto trees = read(text);
    ASSERT_EQ(trees.size(), 8u);
    std::size_t described = 0;
    for (const auto& w : trees[7].warnings) described += w.find("splits into 8 trees") != std::string::npos;
    EXPECT_EQ(described, 5u);
    EXPECT_TRUE(has_warning(
        trees[7], "inline.mtg: plant 'P1': 2 more part(s) not linked to the rest are not described"));
  }
}

TEST(MtgReader, CaretIsOptionalAtDepthZero) {
  // code_file.mtg writes `<I7<I8` and `/I10<...` at depth 0 without `^`.
  const std::string text = header() + code(0, "/P1/U1/E1", "0|0|1|4") + code(0, "<E2", "0|0|2|4") +
                           code(0, "<U2") + code(0, "/E3", "0|0|3|4");
  const Tree t = read_one(text);
  EXPECT_EQ(parent_of(t, "P1/U1/E2"), "P1/U1/E1");
  EXPECT_EQ(parent_of(t, "P1/U2/E3"), "P1/U1/E2");
}

TEST(MtgReader, DedentToALevelNoLineOpenedIsRejected) {
  const std::string text =
      header() + code(0, "/P1/U1/E1", "0|0|1|4") + code(2, "+U2/E1", "1|0|1|2") + code(1, "^<E2", "2|0|1|2");
  const std::string msg = read_error(text);
  EXPECT_CONTAINS(msg, "inline.mtg:" + std::to_string(first_code_line() + 2) + ":");
  EXPECT_CONTAINS(msg, "matches no enclosing line");
}

TEST(MtgReader, SeveralPlantsGiveSeveralTreesAndPlantsWithoutCoordinatesAreSkipped) {
  const std::string text = header() + code(0, "/P1/U1/E1", "0|0|1|4") + code(0, "^<E2", "0|0|2|4") +
                           code(0, "/P2/U1/E1", "5|0|1|4") + code(0, "/P3/U1/E1") +
                           code(0, "/P4/U1/E1", "9|0|1|4");
  const auto trees = read(text);
  ASSERT_EQ(trees.size(), 3u);
  EXPECT_EQ(trees[0].name, "P1");
  EXPECT_EQ(trees[0].size(), 2u);
  EXPECT_EQ(trees[1].name, "P2");
  EXPECT_EQ(trees[2].name, "P4");
  EXPECT_TRUE(has_warning(trees[0], "1 plant(s) without coordinates at scale 3 skipped: P3"));
}

// ----- lines and values -----------------------------------------------------------------------

TEST(MtgReader, DatedReobservationsKeepTheLatestValuesAndCreateNothing) {
  const std::vector<std::string> extra{"Date|DD/MM/YYYY"};
  const std::string text = header(extra) + code(0, "/P1/U1/E1", "0|0|1|4|16/07/2007") + "*" +
                           tabs("||||||||6|31/12/2007\n") + "*" + tabs("||||||||7.5\n") +
                           code(0, "^<E2", "0|0|2|4|16/07/2007");
  const Tree t = read_one(text);
  ASSERT_EQ(t.size(), 2u);
  const Node& e1 = node(t, "P1/U1/E1");
  EXPECT_DOUBLE_EQ(e1.radius, 3.75);
  EXPECT_EQ(e1.attributes[4], "31/12/2007");
  EXPECT_TRUE(has_warning(t, "2 '*' re-observation line(s)"));
  EXPECT_CONTAINS(read_error(header() + "*" + tabs("|||||1|1|1|1\n")), "before any entity");
}

TEST(MtgReader, CrlfTrailingTabsAndTabOnlyRowsChangeNothing) {
  const std::string plain =
      header() + code(0, "/P1/U1/E1", "0|0|1|4") + code(1, "+U2/E1", "1|0|1|2") + code(0, "^<E2", "0|0|2|4");
  std::string messy;
  for (char c : plain) messy += c == '\n' ? std::string("\t\t\t\r\n") : std::string(1, c);
  messy = "\t\t\t\r\n" + messy + "\t\t\t\t\t\t\t\t\r\n\r\n";
  const Tree a = read_one(plain), b = read_one(messy);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.nodes[i].position, b.nodes[i].position);
    EXPECT_EQ(a.nodes[i].parent, b.nodes[i].parent);
    EXPECT_EQ(a.nodes[i].source.line, b.nodes[i].source.line - 1);
  }
}

TEST(MtgReader, AcceptsEveryTypeSeenAndKeepsValuesRaw) {
  const std::vector<std::string> extra{"isAlive|BOOLEAN", "date|DD/MM/YY", "Length|ALPHA", "name|STRING",
                                       "n|INT"};
  const std::string text = header(extra) + code(0, "/P1/U1/E1", "0|0|1|4|true|1994/04/28|12.5|a b|x");
  const Tree t = read_one(text);
  EXPECT_EQ(t.nodes[0].attributes,
            (std::vector<std::string>{"0", "0", "1", "4", "true", "1994/04/28", "12.5", "a b", "x"}));
}

TEST(MtgReader, AcceptsHeaderSpellingsCommentsAndAMissingRootRow) {
  const std::string text = tabs(
                               "# a comment before everything\n\t\t\n"
                               "CODE :  |FORM-A|||\n"
                               "CLASSES :\n"
                               "SYMBOL|SCALE|DECOMPOSITION|INDEXATION|DEFINITION\n"
                               "P |1 |CONNECTED|FREE|EXPLICIT # comment after the columns\n"
                               "E|2|FREE    |FREE\n"
                               "DESCRIPTION :\n"
                               "FEATURES :\n"
                               "NAME|TYPE|||\n"
                               "XX|INT\n"
                               "YY|REAL # mm\n"
                               "ZZ|REAL\n"
                               "Diameter|REAL\n"
                               "H/W_L|REAL\n"
                               "MTG :\n"
                               "TOPO|||XX|YY|ZZ|Diameter|H/W_L\n") +
                           "/P" + tabs("|||||||\n") + "\t/E1" + tabs("||0.5|0|1|2|\n") +
                           "# MODIFYING this line\n" + "\t\t# commented-out code\n" + "\t ^<E2 " +
                           tabs("||0|0|2|2\n");
  const Tree t = read_one(text);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.name, "P");  // a label without an index
  EXPECT_EQ(parent_of(t, "P/E2"), "P/E1");
  EXPECT_EQ(node(t, "P/E1").position.x(), 0.5);  // an XX declared INT holding a decimal
}

TEST(MtgReader, ValuesAreInAbsoluteColumnsAndAPlusInsideANumberIsNotABranch) {
  const std::string text = header() +
                           code(0, "/P1/U1/E1", " 0.0000e+00 | 1.5e+00 | 2.2903e+00 | 3.9150e+00 ") +
                           code(2, "+E1", "1e+00|0|2.5|1");  // padding shrinks as indentation grows
  const auto trees = read(text);
  ASSERT_EQ(trees.size(), 1u);
  const Tree& t = trees[0];
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(node(t, "P1/U1/E1").position, Eigen::Vector3d(0, 1.5, 2.2903));
  EXPECT_DOUBLE_EQ(node(t, "P1/U1/E1").radius, 3.915 / 2);
  EXPECT_EQ(node(t, "P1/U1/E1").attributes[2], "2.2903e+00");
}

TEST(MtgReader, MisalignedValuesAreRejected) {
  const std::string text = header() + "/P1/U1/E1\t\t0\t0\t1\t4\n";
  const std::string msg = read_error(text);
  EXPECT_CONTAINS(msg, "inline.mtg:" + std::to_string(first_code_line()) + ":");
  EXPECT_CONTAINS(msg, "is a tab missing?");
}

TEST(MtgReader, StrayNumberBeforeAMarkIsIgnoredWithAWarning) {
  // MAppleT writes `1/G1` and `2^<G2`.
  const std::string text =
      header() + code(0, "/P1") + code(1, "1/U1/E1", "0|0|1|4") + code(1, "2^<E2", "0|0|2|4");
  const Tree t = read_one(text);
  EXPECT_EQ(parent_of(t, "P1/U1/E2"), "P1/U1/E1");
  EXPECT_TRUE(has_warning(t, "ignored '1' before '/U1/E1'"));
}

// ----- errors with their line -----------------------------------------------------------------

TEST(MtgReader, BadSyntaxNamesTheLine) {
  const long line = first_code_line() + 1;
  const std::string ok = header() + code(0, "/P1/U1/E1", "0|0|1|4");
  auto msg = read_error(ok + code(0, "^<E2x", "0|0|2|4"));
  EXPECT_CONTAINS(msg, "inline.mtg:" + std::to_string(line) + ": bad entity label 'E2x'");
  EXPECT_CONTAINS(read_error(ok + code(0, "^<", "0|0|2|4")), "missing entity label after '<'");
  EXPECT_CONTAINS(read_error(ok + code(0, "E2", "0|0|2|4")), "must start with '/', '<', '+' or '^'");
  EXPECT_CONTAINS(read_error(ok + code(0, "^", "0|0|2|4")), "'^' without an entity");
  EXPECT_CONTAINS(read_error(ok + code(0, "^<E2 +E3", "0|0|2|4")), "unexpected text '+E3'");
  EXPECT_CONTAINS(read_error(ok + tabs("|||||1|2|3|4\n")), "no entity code");
  EXPECT_CONTAINS(read_error(ok + code(0, "^<E99999999999999999", "0|0|2|4")), "too large");
}

TEST(MtgReader, UndeclaredClassIsRejectedWithItsLine) {
  const std::string text = header() + code(0, "/P1/U1/E1", "0|0|1|4") + code(0, "^<E2<Q2", "0|0|2|4");
  EXPECT_CONTAINS(read_error(text), "inline.mtg:" + std::to_string(first_code_line() + 1) +
                                        ": undeclared class 'Q' in '^<E2<Q2'");
}

TEST(MtgReader, UndeclaredSymbolOpeningTheCodeNamesTheRoot) {
  // simple_plant.mtg and coffee.mtg (MultiScaleTreeGraph.jl) start with `/Scene0`.
  const std::string text =
      header() + code(0, "/Scene0") + code(0, "^/P1/U1/E1", "0|0|1|4") + code(0, "^<E2", "0|0|2|4");
  const Tree t = read_one(text);
  EXPECT_EQ(t.size(), 2u);
  EXPECT_EQ(t.name, "P1");
  EXPECT_TRUE(has_warning(t, "undeclared class 'Scene' in '/Scene0' taken as the scale-0 root"));
  // Anywhere else it is an error, and so is a declared scale-0 class.
  EXPECT_CONTAINS(read_error(header() + code(0, "/P1/U1/E1", "0|0|1|4") + code(0, "/Scene0")),
                  "undeclared class 'Scene'");
}

TEST(MtgReader, AFinerClassCannotFollowACoarserEntity) {
  const std::string text = header() + code(0, "/P1/U1") + code(0, "^+E1", "0|0|1|4");
  EXPECT_CONTAINS(read_error(text),
                  "class 'E' is at scale 3 but 'U1' (scale 2) has no entity at that scale to branch from");
}

TEST(MtgReader, NonNumericGeometryValueNamesLineAndFeature) {
  const std::string text = header() + code(0, "/P1/U1/E1", "0|0|1|4") + code(0, "^<E2", "abc|0|2|4");
  EXPECT_CONTAINS(read_error(text), "inline.mtg:" + std::to_string(first_code_line() + 1) +
                                        ": feature XX of 'P1/U1/E2': expected a number, found 'abc'");
  EXPECT_CONTAINS(read_error(header() + code(0, "/P1/U1/E1", "0|0|1|big")), "feature TopDia of 'P1/U1/E1'");
  EXPECT_CONTAINS(read_error(header() + code(0, "/P1/U1/E1", "nan|0|1|4")), "expected a number, found 'nan'");
}

TEST(MtgReader, PartialCoordinatesAreRejected) {
  EXPECT_CONTAINS(read_error(header() + code(0, "/P1/U1/E1", "0||1|4")),
                  "has only some coordinates: YY missing");
}

TEST(MtgReader, HeaderErrors) {
  EXPECT_CONTAINS(read_error("hello\n"), "inline.mtg:1: expected the MTG header");
  EXPECT_CONTAINS(read_error(tabs("CODE:|FORM-B\n")), "FORM-B is not supported");
  EXPECT_CONTAINS(read_error(tabs("CODE:|FORM-A\nCLASSES:\nP|1|FREE|FREE|EXPLICIT\n")), "no MTG: section");
  EXPECT_CONTAINS(read_error(tabs("CODE:|FORM-A\nCLASSES:\nP|x|FREE|FREE|EXPLICIT\n")),
                  "SCALE must be an integer");
  EXPECT_CONTAINS(read_error(tabs("CLASSES:\nP|1\nP|2\nMTG:\nTOPO\n")),
                  "class 'P' declared twice (first on line 2)");
  EXPECT_CONTAINS(read_error(tabs("CLASSES:\nP|1\nFEATURES:\nXX\nMTG:\nTOPO\n")), "feature 'XX' has no TYPE");
  EXPECT_CONTAINS(read_error(tabs("CLASSES:\nP|1\nMTG:\n/P1\n")), "expected the column header");
  EXPECT_CONTAINS(read_error(tabs("CLASSES:\nP|1\nMTG:\nTOPO||A B\n")), "names must be separated by tabs");
}

// ----- geometry and radii ---------------------------------------------------------------------

TEST(MtgReader, FileWithoutCoordinatesSaysWhatItHasAndWhatIsMissing) {
  const std::string text = tabs(
      "CODE:|FORM-A\nCLASSES:\nSYMBOL|SCALE|DECOMPOSITION|INDEXATION|DEFINITION\n$|0|FREE|FREE|IMPLICIT\n"
      "P|1|FREE|FREE|EXPLICIT\nE|2|FREE|FREE|EXPLICIT\nDESCRIPTION:\nFEATURES:\nNAME|TYPE\nLength|REAL\n"
      "MTG:\nENTITY-CODE|||Length\n/P1|||\n|/E1<<E4||3\n");
  const std::string msg = read_error(text);
  EXPECT_CONTAINS(msg, "inline.mtg: no coordinates: 5 entities in 1 plant (1 P at scale 1, 4 E at scale 2)");
  EXPECT_CONTAINS(msg, "features: Length");
  EXPECT_CONTAINS(msg, "needs XX, YY and ZZ");
}

TEST(MtgReader, CoordinatesWithoutDiametersSayHowToNameThem) {
  const std::string text = tabs(
      "CLASSES:\nE|1\nFEATURES:\nXX|REAL\nYY|REAL\nZZ|REAL\nThickness|REAL\nMTG:\nTOPO||XX|YY|ZZ|Thickness\n"
      "/E1||0|0|1|3\n^<E2||0|0|2|2\n");
  const std::string msg = read_error(text);
  EXPECT_CONTAINS(msg, "coordinates but no diameters");
  EXPECT_CONTAINS(msg, "--radius-feature NAME or --diameter-feature NAME");
  ReadOptions o = no_merge();
  o.diameter_feature = "Thickness";
  const Tree t = read_one(text, o);
  EXPECT_DOUBLE_EQ(t.nodes[1].radius, 1.0);
  o = no_merge();
  o.radius_feature = "thickness";  // matched without case
  EXPECT_DOUBLE_EQ(read_one(text, o).nodes[1].radius, 2.0);
}

TEST(MtgReader, NamedRadiusFeatureMustExist) {
  ReadOptions o = no_merge();
  o.radius_feature = "r";
  const std::string text = header() + code(0, "/P1/U1/E1", "0|0|1|4");
  EXPECT_CONTAINS(
      read_error(text, o),
      "inline.mtg: radius feature 'r' is not a feature of this file (features: XX, YY, ZZ, TopDia)");
  o.diameter_feature = "TopDia";
  EXPECT_CONTAINS(read_error(text, o), "not both");
}

TEST(MtgReader, RadiusFeatureWinsOverADiameterFeature) {
  // mappleT_F_0.mtg carries both radius (in the coordinates' unit) and TopDia (in mm).
  const std::string text = header({"radius|REAL"}) + code(0, "/P1/U1/E1", "0|0|1|30|0.015");
  EXPECT_DOUBLE_EQ(read_one(text).nodes[0].radius, 0.015);
}

TEST(MtgReader, BottomDiameterFillsTheParentsMissingTop) {
  // PlantFrame: BottomDiameter(x) = TopDiameter(Parent(x)).
  const std::string text =
      header({"BottomDia|REAL"}) + code(0, "/P1/U1/E1", "0|0|1||") + code(0, "^<E2", "0|0|2|6|8");
  const Tree t = read_one(text);
  EXPECT_DOUBLE_EQ(node(t, "P1/U1/E1").radius, 4.0);
  EXPECT_DOUBLE_EQ(node(t, "P1/U1/E2").radius, 3.0);
}

TEST(MtgReader, MissingDiametersAreInterpolatedByArcLengthAlongTheAxis) {
  const std::string text = header() + code(0, "/P1/U1/E1", "0|0|1|10") + code(0, "^<E2", "0|0|2|") +
                           code(1, "+U2/E1", "1|0|2|") +
                           code(1, "^<E2", "2|0|2|") +  // a branch with no values
                           code(0, "^<E3", "0|0|4|") + code(0, "^<E4", "0|0|5|2") + code(0, "^<E5", "0|0|6|");
  const Tree t = read_one(text);
  EXPECT_DOUBLE_EQ(node(t, "P1/U1/E2").radius, 4.0);  // 1/4 of the way from 5 to 1
  EXPECT_DOUBLE_EQ(node(t, "P1/U1/E3").radius, 2.0);  // 3/4 of the way
  EXPECT_DOUBLE_EQ(node(t, "P1/U1/E5").radius, 1.0);  // constant beyond the last value
  EXPECT_DOUBLE_EQ(node(t, "P1/U2/E2").radius, 4.0);  // a branch without values: its bearer's
  // Before the first value of an axis: constant too.
  const Tree u = read_one(header() + code(0, "/P1/U1/E1", "0|0|1|") + code(0, "^<E2", "0|0|2|6"));
  EXPECT_DOUBLE_EQ(u.nodes[0].radius, 3.0);
}

TEST(MtgReader, ZeroDiametersCountAsMissing) {
  const Tree t = read_one(header() + code(0, "/P1/U1/E1", "0|0|1|4") + code(0, "^<E2", "0|0|2|0"));
  EXPECT_DOUBLE_EQ(t.nodes[1].radius, 2.0);
  EXPECT_TRUE(has_warning(t, "1 zero or negative diameter/radius value(s) taken as missing"));
}

TEST(MtgReader, TreeWithoutAnyDiameterValueIsRejected) {
  const std::string msg = read_error(header() + code(0, "/P1/U1/E1", "0|0|1|") + code(0, "^<E2", "0|0|2|"));
  EXPECT_CONTAINS(
      msg, "no radius for the tree starting at 'P1/U1/E1': none of its 2 nodes has a value of 'TopDia'");
}

TEST(MtgReader, EntitiesWithoutCoordinatesOutsideLocatedOnesAreSkipped) {
  // E1 is before any located entity (and no complex is located): skipped. E4 is after the
  // last one: skipped, and the branch it bears hangs from E3.
  const std::string text = header() + code(0, "/P1/U1/E1") + code(0, "^<E2", "0|0|2|4") +
                           code(0, "^<E3", "0|0|3|4") + code(0, "^<E4") + code(1, "+U2/E1", "1|0|3|2");
  const Tree t = read_one(text);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(t.root)].source.label, "P1/U1/E2");
  EXPECT_EQ(parent_of(t, "P1/U2/E1"), "P1/U1/E3");
  EXPECT_TRUE(has_warning(t, "2 skipped"));
}

TEST(MtgReader, PlantStartsAtItsLocatedComplex) {
  // agraf.mtg: U94 has XX/YY/ZZ = 0, its E1..E34 none, E35 some: E1..E34 go from U94 to E35.
  const std::string text = header() + code(0, "/P1/U1", "0|0|0|") + code(0, "^/E1<<E4", "0|0|8|4");
  const Tree t = read_one(text);
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(t.root)].position, Eigen::Vector3d(0, 0, 2));
}

TEST(MtgReader, DressingFileUnitsConvertDiametersIntoTheCoordinateUnit) {
  const auto dir = test::scratch_dir("mtg_drf");
  const std::string mtg = (dir / "tree.mtg").string();
  const std::string text = header() + code(0, "/P1/U1/E1", "0|0|1|330");
  { std::ofstream(dir / "tree.drf") << "# dressing\r\nDiameterUnit = 10\r\nLengthUnit = 1 # mm\r\n"; }
  const auto trees = read_mtg(text, mtg, no_merge());
  ASSERT_EQ(trees.size(), 1u);
  EXPECT_DOUBLE_EQ(trees[0].nodes[0].radius, 16.5);  // 330 tenths of a length unit, halved
  EXPECT_EQ(trees[0].unit, "");
  { std::ofstream(dir / "tree.drf") << "DiameterUnit = 10\nLengthUnit = 0\n"; }
  const std::string msg = input_error([&] { read_mtg(text, mtg, no_merge()); });
  EXPECT_CONTAINS(msg, (dir / "tree.drf").string() + ":2: LengthUnit must be a positive number, found '0'");
}

TEST(MtgReader, UnitCommentOfArbormeshFilesIsRead) {
  const Tree t = read_one("# unit: cm\n" + header() + code(0, "/P1/U1/E1", "0|0|1|4"));
  EXPECT_EQ(t.unit, "cm");
  EXPECT_EQ(read_one("# unit undeclared\n" + header() + code(0, "/P1/U1/E1", "0|0|1|4")).unit, "");
  const Tree u = read_one("# units = parsec\n" + header() + code(0, "/P1/U1/E1", "0|0|1|4"));
  EXPECT_EQ(u.unit, "");
  EXPECT_TRUE(has_warning(u, "inline.mtg:1: unknown unit 'parsec' in the unit comment"));
}

TEST(MtgReader, UndeclaredColumnIsKeptAsTextWithAWarning) {
  const std::string text = header() + code(0, "/P1/U1/E1", "0|0|1|4");
  const std::string with_modality =
      text.substr(0, text.rfind("TopDia\n")) + "TopDia\tModality\n" + code(0, "/P1/U1/E1", "0|0|1|4|x");
  const Tree t = read_one(with_modality);
  EXPECT_EQ(t.attribute_names.back(), "Modality");
  EXPECT_EQ(t.nodes[0].attributes.back(), "x");
  EXPECT_TRUE(has_warning(t, "column 'Modality' is not declared in FEATURES:"));
}

// A small file, corrupted thousands of ways: each gives a valid tree or an InputError.
TEST(MtgReader, CorruptedInputNeverCrashes) {
  const std::string good = header({"BottomDia|REAL"}) + code(0, "/P1/U1/E1", "0|0|1|4|5") +
                           code(0, "^<E2<<E4", "0|0|2|4|") + code(1, "+U2/E1", "1|0|2|2|3") +
                           code(2, "^<E2", "2|0|2||") + code(1, "^<U3") + code(1, "^/E1", "3|0|2|2|") +
                           code(0, "^<E5", "0|0|3|") + "*" + tabs("|||||||||1\n");
  ASSERT_EQ(read(good).at(0).size(), 8u);
  std::mt19937 rng(12345);
  const std::string alphabet = "\t\n /<+^*#E1U0P$:.-e";
  int loaded = 0, rejected = 0;
  for (int round = 0; round < 3000; ++round) {
    std::string s = good;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits && !s.empty(); ++k) {
      const std::size_t at = rng() % s.size();
      switch (rng() % 3) {
        case 0:
          s[at] = alphabet[rng() % alphabet.size()];
          break;
        case 1:
          s.erase(at, 1 + rng() % 3);
          break;
        default:
          s.insert(at, 1, alphabet[rng() % alphabet.size()]);
          break;
      }
    }
    try {
      for (const Tree& t : read_mtg(s, "fuzz.mtg", no_merge())) check_tree_invariants(t);
      ++loaded;
    } catch (const core::InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("fuzz.mtg", 0), 0u) << e.what();
      ++rejected;
    }
  }
  EXPECT_GT(loaded, 0);
  EXPECT_GT(rejected, 0);
}

// ----- the real files -------------------------------------------------------------------------

std::vector<Tree> read_file(const std::string& path, const ReadOptions& options = no_merge()) {
  auto trees = read_mtg(detail::read_text_file(path), path, options);
  for (const Tree& t : trees) check_tree_invariants(t);
  return trees;
}

TEST(MtgRealFiles, WalnutGivesOneTreeOfAll6427Entities) {
  AM_REQUIRE_DATA(path, "mtg/walnut.mtg");
  const auto start = std::chrono::steady_clock::now();
  const auto trees = read_file(path);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("walnut_read_seconds", std::to_string(seconds));
  EXPECT_LT(seconds, 2.0);  // ~0.01 s in Release; generous for sanitizer builds
  ASSERT_EQ(trees.size(), 1u);
  const Tree& t = trees[0];
  EXPECT_EQ(t.size(), 6427u);  // openalea: 6428 vertices, the scale-0 root included
  EXPECT_EQ(t.name, "S1");
  EXPECT_EQ(t.unit, "");
  EXPECT_EQ(t.attribute_names, (std::vector<std::string>{"XX", "YY", "ZZ", "bottomdiameter", "topdiameter"}));
  const Node& root = t.nodes[static_cast<std::size_t>(t.root)];
  EXPECT_EQ(root.source.line, 29);
  EXPECT_EQ(root.position, Eigen::Vector3d(-2.5, -17.68, 121.43));
  EXPECT_DOUBLE_EQ(root.radius, 9.0);
  // Line 2094 (`+V1`) has diameters but no coordinates: placed between its neighbours.
  for (const Node& n : t.nodes) {
    if (n.source.line == 2094) {
      EXPECT_NEAR(n.position.z(), (533.64 + 535.24) / 2, 1e-9);
    }
  }
  // read_trees merges coincident nodes; the reader does not.
  ReadOptions merging;
  EXPECT_EQ(read_file(path, merging)[0].size(), 6427u);
}

TEST(MtgRealFiles, MappleTF0LoadsItsCoordinatesAndRadii) {
  AM_REQUIRE_DATA(path, "mtg/mappleT_F_0.mtg");
  const auto trees = read_file(path);
  ASSERT_EQ(trees.size(), 1u);
  const Tree& t = trees[0];
  EXPECT_EQ(t.name, "T1");
  EXPECT_EQ(t.size(), 4539u);
  const Node& root = t.nodes[static_cast<std::size_t>(t.root)];
  EXPECT_EQ(root.source.label, "T1/G1/M1");
  EXPECT_EQ(root.position, Eigen::Vector3d(0, 0, 0.0181));
  EXPECT_DOUBLE_EQ(root.radius, 0.0152);  // the `radius` feature, in metres like XX/YY/ZZ
  const TreeStats s = compute_stats(t);
  EXPECT_NEAR(s.height, 2.29, 0.01);
}

TEST(MtgRealFiles, MappleT1995KeepsItsExponentValues) {
  AM_REQUIRE_DATA(path, "mtg/mappleT_1995_06_11.mtg");
  const auto trees = read_file(path);
  // G1 is written twice (`^/M1` after M20, line 67; openalea makes that M1 a second root), but
  // G decomposes <-LINEAR: the second chain follows the first, and the plant is one tree.
  ASSERT_EQ(trees.size(), 1u);
  const Tree& t = trees[0];
  EXPECT_EQ(t.name, "T1");
  EXPECT_EQ(t.size(), 191u);  // every M, all 191 lines of one (read_trees merges the coincident ones)
  EXPECT_TRUE(has_warning(t, "mappleT_1995_06_11.mtg:46: ignored '1' before '/G1'"));
  EXPECT_TRUE(
      has_warning(t,
                  "first 'T1/G1/M1' (line 67) after 'T1/G1/M20' (line 66) in 'T1/G1', whose class 'G' "
                  "decomposes <-LINEAR"));
  EXPECT_FALSE(has_warning(t, "splits into"));
  EXPECT_TRUE(has_warning(t, "are diameters in another unit"));  // TopDia in mm, XX in m
  bool seen = false, second_chain = false;
  for (const Node& n : t.nodes) {
    if (n.source.line == 67) {
      second_chain = true;
      EXPECT_EQ(t.nodes[static_cast<std::size_t>(n.parent)].source.line, 66);
    }
    if (n.source.line == 88) {  // `^/M1  3.2116e+00  -2.3824e-03  1.7625e-03  5.4552e-01`
      seen = true;
      EXPECT_EQ(n.position, Eigen::Vector3d(-2.3824e-03, 1.7625e-03, 5.4552e-01));
      EXPECT_DOUBLE_EQ(n.radius, 3.2116 / 2);
      EXPECT_EQ(n.source.label, "T1/I3/M1");
      EXPECT_EQ(t.nodes[static_cast<std::size_t>(n.parent)].source.label, "T1/G1/M20");
      EXPECT_EQ(t.nodes[static_cast<std::size_t>(n.parent)].source.line, 86);
    }
    if (n.source.line == 61) {
      EXPECT_EQ(n.attributes[3], "2.7100e-02");  // ZZ of M15
    }
  }
  EXPECT_TRUE(seen);
  EXPECT_TRUE(second_chain);
  // G2 (line 226) follows G1: its first M follows the last M of G1's second chain (line 225).
  for (const Node& n : t.nodes)
    if (n.source.line == 227) {
      EXPECT_EQ(t.nodes[static_cast<std::size_t>(n.parent)].source.line, 225);
    }
}

TEST(MtgRealFiles, AgrafInterpolatesItsSparseGeometryAndDiameters) {
  AM_REQUIRE_DATA(path, "mtg/agraf.mtg");
  const auto trees = read_file(path);
  ASSERT_EQ(trees.size(), 1u);
  const Tree& t = trees[0];
  EXPECT_EQ(t.name, "P1");
  EXPECT_TRUE(has_warning(t, "LengthUnit/DiameterUnit = 0.1 from"));
  const int top = t.attribute_index("TopDia");
  ASSERT_GE(top, 0);
  // E35 of the trunk: TopDia 330 in tenths of the coordinate unit (agraf.drf).
  const Node& e35 = node(t, "P1/U94/E35");
  EXPECT_EQ(e35.position, Eigen::Vector3d(-19, -20, 825));
  EXPECT_DOUBLE_EQ(e35.radius, 16.5);
  // E1..E34 of the trunk run from U94 (0, 0, 0) to E35.
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(t.root)].source.label, "P1/U94/E1");
  EXPECT_NEAR((t.nodes[static_cast<std::size_t>(t.root)].position - e35.position / 35).norm(), 0, 1e-9);
  EXPECT_EQ(parent_of(t, "P1/D94/E1"), "P1/U94/E35");
  double known_min = 1e300, known_max = 0;
  std::size_t unknown = 0;
  for (const Node& n : t.nodes) {
    EXPECT_TRUE(std::isfinite(n.radius) && n.radius > 0) << n.source.label;
    const std::string& v = n.attributes[static_cast<std::size_t>(top)];
    if (v.empty() || v == "0") {
      ++unknown;
      continue;
    }
    known_min = std::min(known_min, n.radius);
    known_max = std::max(known_max, n.radius);
  }
  EXPECT_GT(unknown, 1000u);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Node& n = t.nodes[i];
    const std::string& v = n.attributes[static_cast<std::size_t>(top)];
    if (!v.empty() && v != "0") continue;
    EXPECT_GE(n.radius, known_min);
    EXPECT_LE(n.radius, known_max);
    // Between a measured parent and a measured only child, the value lies between theirs.
    if (n.parent < 0 || n.children.size() != 1) continue;
    const Node& p = t.nodes[static_cast<std::size_t>(n.parent)];
    const Node& c = t.nodes[static_cast<std::size_t>(n.children[0])];
    if (p.attributes[static_cast<std::size_t>(top)].empty() ||
        c.attributes[static_cast<std::size_t>(top)].empty())
      continue;
    EXPECT_GE(n.radius, std::min(p.radius, c.radius) - 1e-12) << n.source.label;
    EXPECT_LE(n.radius, std::max(p.radius, c.radius) + 1e-12) << n.source.label;
  }
}

TEST(MtgRealFiles, FilesWithoutCoordinatesAreRejectedSayingWhatTheyHave) {
  AM_REQUIRE_DATA(coffee, "mtg/coffee.mtg");
  std::string msg = input_error([&] { read_file(coffee); });
  EXPECT_EQ(msg.rfind(coffee + ": no coordinates: 4191 entities in 1 plant (", 0), 0u) << msg;
  EXPECT_CONTAINS(msg, "1853 Metamer at scale 6");
  EXPECT_CONTAINS(msg, "XInsertionAngle");
  EXPECT_CONTAINS(msg, "but the file has no XX, YY or ZZ feature");
  AM_REQUIRE_DATA(wij10, "mtg/wij10.mtg");
  msg = input_error([&] { read_file(wij10); });
  EXPECT_EQ(msg.rfind(wij10 + ": no coordinates: 5754 entities in 10 plants", 0), 0u) << msg;
  EXPECT_CONTAINS(msg, "diabase, diasom, longueur");
  EXPECT_CONTAINS(msg, "needs XX, YY and ZZ");
}

TEST(MtgRealFiles, ReconstructedAppletreeHasNoDiameters) {
  AM_REQUIRE_DATA(path, "mtg/reconstructed_appletree.mtg");
  const std::string msg = input_error([&] { read_file(path); });
  EXPECT_EQ(msg.rfind(path + ": coordinates but no diameters", 0), 0u) << msg;
  EXPECT_CONTAINS(msg, "--diameter-feature");
}

// Every file of ../shared/data/mtg and what becomes of it. A new file fails this test until
// its outcome is written here.
TEST(MtgRealFiles, EveryFileLoadsOrIsRejectedCleanly) {
  const std::string dir = test::data_file("mtg");
  if (dir.empty()) GTEST_SKIP() << "../shared/data/mtg not found";
  struct Outcome {
    std::size_t trees;    // 0 when rejected
    std::size_t nodes;    // of all trees
    const char* message;  // part of the error message
  };
  const std::map<std::string, Outcome> expected{
      {"agraf.mtg", {1, 2778, ""}},
      {"code_file.mtg", {0, 0, ":41: unexpected text '4' in tab field 5"}},  // values one tab left
      {"code_file2.mtg", {0, 0, ": no coordinates: 35 entities"}},
      {"coffee.mtg", {0, 0, ": no coordinates: 4191 entities"}},
      {"mappleT_1995_06_11.mtg", {1, 191, ""}},
      {"mappleT_F_0.mtg", {1, 4539, ""}},
      {"monopodial_plant.mtg", {0, 0, ": no coordinates: 39 entities"}},
      {"mtg1.mtg", {0, 0, ": no coordinates: 6 entities"}},
      {"mtg2.mtg", {0, 0, ": no coordinates: 5 entities"}},
      {"mtg3.mtg", {0, 0, ": no coordinates: 12 entities"}},
      {"mtg4.mtg", {0, 0, ": no coordinates: 46 entities"}},
      {"mtg5.mtg", {0, 0, ": no coordinates: 18 entities"}},
      // `/F1` (scale 5) right under an A (scale 2), then `/I12+U2` asks for a U above I12.
      {"mtg_fig32.mtg", {0, 0, ":38: '+U2' in '/I12+U2': class 'U' is at scale 3"}},
      // MultiScaleTreeGraph.jl writes `+Stem1` for a finer class below Palm1.
      {"palm.mtg", {0, 0, ":21: '+Stem1' in '+Stem1': class 'Stem' is at scale 2"}},
      {"reconstructed_appletree.mtg", {0, 0, ": coordinates but no diameters"}},
      {"simple_plant.mtg", {0, 0, ": no coordinates: 6 entities"}},  // `/Scene0` taken as the root
      {"walnut.mtg", {1, 6427, ""}},
      {"wij10.mtg", {0, 0, ": no coordinates: 5754 entities in 10 plants"}},
  };
  std::size_t seen = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".mtg") continue;
    const std::string name = entry.path().filename().string();
    const std::string path = entry.path().string();
    SCOPED_TRACE(name);
    const auto it = expected.find(name);
    ASSERT_NE(it, expected.end()) << "no expected outcome written for " << name;
    ++seen;
    const Outcome& want = it->second;
    try {
      const auto trees = read_file(path);
      std::size_t nodes = 0;
      for (const Tree& t : trees) nodes += t.size();
      EXPECT_EQ(want.trees, trees.size());
      EXPECT_EQ(want.nodes, nodes);
    } catch (const core::InputError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(want.trees, 0u) << msg;
      EXPECT_EQ(msg.rfind(path + ":", 0), 0u) << msg;
      EXPECT_CONTAINS(msg, want.message);
    }
  }
  EXPECT_EQ(seen, expected.size());
}

// A rose-like plant: stems E with Diameter, leaflets L and flowers F at the same scale without
// (as MTG_IN_THE_WILD.md's files mix leaves, flowers and internodes at one scale). L3 hangs on
// L1, F1 on the side stem E4, F2 ends the main stem.
std::string rose() {
  const std::string h = tabs(
      "CODE:|FORM-A\n\nCLASSES:\nSYMBOL|SCALE|DECOMPOSITION|INDEXATION|DEFINITION\n$|0|FREE|FREE|IMPLICIT\n"
      "P|1|FREE|FREE|EXPLICIT\nU|2|FREE|FREE|EXPLICIT\nE|3|FREE|FREE|EXPLICIT\nL|3|FREE|FREE|EXPLICIT\n"
      "F|3|FREE|FREE|EXPLICIT\n\nDESCRIPTION:\nLEFT|RIGHT|RELTYPE|MAX\n\nFEATURES:\nNAME|TYPE\nXX|REAL\n"
      "YY|REAL\nZZ|REAL\nDiameter|REAL\n\nMTG:\nENTITY-CODE|||||XX|YY|ZZ|Diameter\n");
  return h + code(0, "/P1/U1/E1", "0|0|1|8") + code(0, "^<E2", "0|0|2|6") + code(1, "+L1", "0.5|0|2.2|") +
         code(1, "^<L3", "0.8|0|2.3|") + code(1, "+L2", "-0.5|0|2.2|") + code(0, "^<E3", "0|0|3|4") +
         code(1, "+E4", "0.5|0|3.5|2") + code(1, "^<F1", "0.7|0|3.8|") + code(0, "^<F2", "0|0|3.6|");
}

std::size_t count_class(const Tree& t, char symbol) {
  std::size_t n = 0;
  for (const Node& node : t.nodes) {
    const std::string& l = node.source.label;
    const std::size_t slash = l.rfind('/');
    n += l.size() > slash + 1 && l[slash + 1] == symbol;
  }
  return n;
}

TEST(MtgOrgans, ClassesWithoutDiametersBesideMeasuredStemsAreLeftOutWithAWarning) {
  const Tree t = read_one(rose());
  EXPECT_EQ(t.size(), 4u);
  EXPECT_EQ(count_class(t, 'E'), 4u);
  std::string all;
  for (const auto& w : t.warnings) all += w + "\n";
  EXPECT_CONTAINS(all, "class(es) L (3), F (2) at scale 3 carry no diameter while E do: left out");
  EXPECT_CONTAINS(all, "--symbols E,L,F");
}

TEST(MtgOrgans, SymbolsKeepAndDropSymbolsLeaveOutWithWhatHangsOnThem) {
  ReadOptions o = no_merge();
  o.symbols = {"E", "L", "F"};
  const Tree every = read_one(rose(), o);
  EXPECT_EQ(every.size(), 9u);
  for (const Node& n : every.nodes) EXPECT_GT(n.radius, 0.0);
  o.symbols = {"E"};
  EXPECT_EQ(read_one(rose(), o).size(), 4u);
  o.symbols = {"U"};  // a coarser class keeps what it is made of
  EXPECT_EQ(read_one(rose(), o).size(), 9u);
  o.symbols.clear();
  o.drop_symbols = {"F"};
  const Tree no_flowers = read_one(rose(), o);
  EXPECT_EQ(no_flowers.size(), 7u);
  EXPECT_EQ(count_class(no_flowers, 'F'), 0u);
  o.drop_symbols = {"L"};
  const Tree no_leaves = read_one(rose(), o);
  EXPECT_EQ(no_leaves.size(), 6u);
  EXPECT_EQ(count_class(no_leaves, 'L'), 0u);
  o.drop_symbols = {"E"};  // everything hangs on E1
  EXPECT_CONTAINS(input_error([&] { read_mtg(rose(), "rose.mtg", o); }),
                  "rose.mtg: no entity with coordinates is left at scale 3 after --symbols/--drop-symbols");
}

TEST(MtgOrgans, UnknownOrContradictorySymbolsAreInputErrors) {
  ReadOptions o = no_merge();
  o.symbols = {"X"};
  EXPECT_CONTAINS(input_error([&] { read_mtg(rose(), "rose.mtg", o); }),
                  "rose.mtg: --symbols 'X' is not a class of this file (classes: ");
  o.symbols = {"E"};
  o.drop_symbols = {"E"};
  EXPECT_CONTAINS(input_error([&] { read_mtg(rose(), "rose.mtg", o); }), "in both --symbols and --drop-symbols");
  o.drop_symbols.clear();
  o.symbols = {"L"};  // leaflets only: coordinates but no diameters
  EXPECT_CONTAINS(input_error([&] { read_mtg(rose(), "rose.mtg", o); }), "rose.mtg:");
}

TEST(MtgOrgans, ClassSummaryCountsEntitiesCoordinatesAndDiameters) {
  const auto classes = summarize_mtg_classes(rose(), "rose.mtg", no_merge());
  auto find = [&](const std::string& s) {
    for (const auto& c : classes)
      if (c.symbol == s) return c;
    ADD_FAILURE() << "no class " << s;
    return MtgClassSummary{};
  };
  EXPECT_EQ(find("E").entities, 4u);
  EXPECT_EQ(find("E").with_coordinates, 4u);
  EXPECT_EQ(find("E").with_diameter, 4u);
  EXPECT_FALSE(find("E").left_out);
  EXPECT_EQ(find("L").entities, 3u);
  EXPECT_EQ(find("L").with_coordinates, 3u);
  EXPECT_EQ(find("L").with_diameter, 0u);
  EXPECT_TRUE(find("L").left_out);
  EXPECT_EQ(find("F").entities, 2u);
  EXPECT_EQ(find("P").entities, 1u);
}

}  // namespace
}  // namespace arbormesh::skeleton
