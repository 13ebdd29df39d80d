#pragma once
// PLY files as the skeleton readers read them (graph_reader.cpp for skeleton graphs,
// cloud_readers.cpp for point clouds): the header's elements and properties, and the body's
// values one at a time (ASCII tokens, binary little or big endian words).

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace arbormesh::skeleton::detail {

enum class PlyType { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

/// The size of one value of `t` in a binary body, in bytes.
std::size_t ply_type_size(PlyType t);
bool is_integer_ply_type(PlyType t);

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::float32;
  bool is_list = false;
  PlyType count_type = PlyType::uint8;
};

struct PlyElement {
  std::string name;  ///< lower case
  long long count = 0;
  long line = 0;  ///< of its `element` line
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { ascii, binary_le, binary_be };

struct PlyHeader {
  PlyFormat format = PlyFormat::ascii;
  std::vector<PlyElement> elements;
  std::vector<std::string> comments;  ///< the text after `comment `, in order
  std::size_t body_start = 0;         ///< byte offset of the body
  long body_line = 0;                 ///< line number of the body's first line (ASCII)

  /// The first element named `name` (lower case), or nullptr.
  const PlyElement* find(const std::string& name) const;
};

/// Parses the header of a PLY file (`bytes` is the whole file or at least its header).
/// @throws core::InputError naming `path` and the line for anything that is not PLY's header
///         syntax (no `ply` first line, unknown format or type, property before any element,
///         no end_header, no format line)
PlyHeader parse_ply_header(std::string_view bytes, const std::string& path);

/// Reads the values of the body one at a time, as text tokens or binary words.
class PlyBody {
 public:
  PlyBody(std::string_view bytes, const PlyHeader& header, const std::string& path)
      : bytes_(bytes), pos_(header.body_start), format_(header.format), line_(header.body_line), path_(path) {}

  /// Starts item `item` of `element`: what read() and end_instance() name in messages (built
  /// only when one is thrown, so that reading stays cheap).
  void begin_instance(const PlyElement& element, long long item) {
    element_ = &element;
    item_ = item;
  }
  /// `vertex 12`: the current item, for the caller's messages.
  std::string what() const;

  /// Reads one value of `property` of the current item: its list count (`count`) or a value.
  /// @throws core::InputError when the file ends or (ASCII) the token is not a number of the type
  double read(const PlyProperty& property, bool count = false);

  /// The line of the value read last (0 in binary files).
  long line() const { return format_ == PlyFormat::ascii ? line_ : 0; }
  /// At most how many more values of at least `min_size` bytes (binary) or one token each
  /// (ASCII: at least two bytes) the rest of the file can hold.
  std::size_t capacity(std::size_t min_size) const;
  /// @throws core::InputError (naming the element's line) when the rest of the file cannot
  ///         hold `element`'s items: a corrupted count must not make a reader reserve memory
  void check_fits(const PlyElement& element) const;
  /// Moves to the next line (ASCII: an element instance per line, as every writer writes it;
  /// values left on a line are an error).
  void end_instance();

 private:
  std::string value_name(const PlyProperty& property, bool count) const;
  std::string_view next_token(const PlyProperty& property, bool count);

  std::string_view bytes_;
  std::size_t pos_;
  PlyFormat format_;
  long line_;
  const std::string& path_;
  const PlyElement* element_ = nullptr;
  long long item_ = 0;
};

}  // namespace arbormesh::skeleton::detail
