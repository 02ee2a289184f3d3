#pragma once
// rigsense-extract's output columns (docs/extract.md's table, in the same order): names, how each
// value is taken from a face row, and the CSV / JSON-lines writers.
#include <cstdint>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "rigsense/face/face_extractor.hpp"

namespace rigsense::extract {

/// What one row is about: the frame and where it came from.
struct FrameInfo {
  std::int64_t frame = 0;
  double timestamp_s = 0;  ///< NaN when unknown
  std::string source;      ///< the image's file name (image folders, sessions); empty for videos
};

/// A cell: a number (NaN: missing), or a text.
struct Cell {
  double number = 0;
  std::string text;
  bool is_text = false;
  bool is_integer = false;
};

struct Column {
  std::string name;
  std::function<Cell(const FrameInfo&, const face::ExtractedFace&)> value;
};

/// Every column, in the documented order.
const std::vector<Column>& all_columns();

/// The columns a --columns list names: comma-separated names, a trailing '*' matching a prefix
/// (x_*, eye_left_*). Empty: all. Throws InvalidArgument naming the unknown name.
std::vector<const Column*> select_columns(const std::string& list);

enum class Format { csv, jsonl };

class RowWriter {
 public:
  /// Creates (truncates) `path`; FileError naming it when it cannot.
  RowWriter(const std::string& path, Format format, std::vector<const Column*> columns);
  void write(const FrameInfo& frame, const face::ExtractedFace& face);
  void flush() { out_.flush(); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  Format format_;
  std::vector<const Column*> columns_;
  std::ofstream out_;
};

}  // namespace rigsense::extract
