#pragma once
// rigsense-extract's output columns (docs/extract.md's tables, in the same order): names, how each
// value is taken from a face row or a body row, and the CSV / JSON-lines writers.
#include <cstdint>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "rigsense/body/pose_estimator.hpp"
#include "rigsense/face/face_extractor.hpp"

namespace rigsense::extract {

/// What one row is about: the frame and where it came from.
struct FrameInfo {
  std::int64_t frame = 0;
  double timestamp_s = 0;  ///< NaN when unknown
  std::string source;      ///< the image's file name (image folders, sessions); empty for videos
};

/// One row of the body file (--body): a person of the frame, or person_id -1 for a frame without one.
struct BodyRow {
  int person_id = -1;
  body::DetectedPerson person;  ///< when person_id >= 0
  double time_ms = 0;           ///< the estimator's time for the frame, shared among its people
};

/// A cell: a number (NaN: missing), or a text.
struct Cell {
  double number = 0;
  std::string text;
  bool is_text = false;
  bool is_integer = false;
};

template <class Row>
struct ColumnOf {
  std::string name;
  std::function<Cell(const FrameInfo&, const Row&)> value;
};
using Column = ColumnOf<face::ExtractedFace>;
using BodyColumn = ColumnOf<BodyRow>;

/// Every face column, in the documented order.
const std::vector<Column>& all_columns();
/// Every body column (<name>.bodies.csv), in the documented order.
const std::vector<BodyColumn>& all_body_columns();

/// The columns of each file that a --columns list names: comma-separated names, a trailing '*'
/// matching a prefix (x_*, eye_left_*, left_*). Empty: all of both. A name matches in the face
/// table, the body table or both (frame, timestamp_s, source, box_*); one that matches in neither
/// throws InvalidArgument naming it.
struct ColumnSelection {
  std::vector<const Column*> faces;
  std::vector<const BodyColumn*> bodies;
};
ColumnSelection select_columns(const std::string& list);

enum class Format { csv, jsonl };

/// Rows of cells under a header of names, as CSV or JSON lines.
class RowWriter {
 public:
  /// Creates (truncates) `path`; FileError naming it when it cannot.
  RowWriter(const std::string& path, Format format, std::vector<std::string> names);
  void write(const std::vector<Cell>& cells);
  void flush() { out_.flush(); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  Format format_;
  std::vector<std::string> names_;
  std::ofstream out_;
};

/// A RowWriter of one table's selected columns.
template <class Row>
class TableWriter {
 public:
  TableWriter(const std::string& path, Format format, std::vector<const ColumnOf<Row>*> columns)
      : columns_(std::move(columns)), writer_(path, format, names(columns_)) {}
  void write(const FrameInfo& frame, const Row& row) {
    cells_.clear();
    for (const auto* column : columns_) cells_.push_back(column->value(frame, row));
    writer_.write(cells_);
  }
  void flush() { writer_.flush(); }
  const std::string& path() const { return writer_.path(); }

 private:
  static std::vector<std::string> names(const std::vector<const ColumnOf<Row>*>& columns) {
    std::vector<std::string> out;
    for (const auto* column : columns) out.push_back(column->name);
    return out;
  }
  std::vector<const ColumnOf<Row>*> columns_;
  RowWriter writer_;
  std::vector<Cell> cells_;
};

}  // namespace rigsense::extract
