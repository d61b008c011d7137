// The record of a session (DESIGN.md "session"): one row of numbers per control cycle, in named
// channels (time, poses, tensions, motor angles, blocks, a caller's extra columns), preallocated
// so that appending a row never allocates; CSV output. The simulator, the device runtime and the
// console share it, and the measures (session/measures.hpp) read it.
#pragma once

#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "cablekit/types.hpp"

namespace cablekit {

/// A group of columns of a record (a pose, a value per cable, ...).
struct RecordChannel {
  std::string name;                  ///< "t", "reference", "tension", ...
  std::vector<std::string> columns;  ///< Column names, as the CSV header writes them.
  int offset = 0;                    ///< Index of its first column in a row.
  /// Number of columns.
  int width() const noexcept { return static_cast<int>(columns.size()); }
};

/// Rows of doubles, one per control cycle, in named channels; capacity fixed by reserve().
class SessionRecord {
 public:
  /// Adds a channel (offline, before the first row); returns its index. Throws cablekit::Error
  /// when the name is taken.
  int addChannel(std::string name, std::vector<std::string> columns);
  /// Room for `rows` rows (offline); clears the rows.
  void reserve(long rows);
  /// Appends a row of zeros and returns it; nullptr when full. Real-time.
  double* appendRow() noexcept;
  /// Forgets the rows, keeps channels and capacity. Real-time.
  void clear() noexcept { rows_ = 0; }

  long rows() const noexcept { return rows_; }
  long capacity() const noexcept { return capacity_; }
  /// Columns of a row (all channels).
  int width() const noexcept { return width_; }
  const std::vector<RecordChannel>& channels() const noexcept { return channels_; }
  /// The channel of that name; nullptr when absent.
  const RecordChannel* channel(std::string_view name) const noexcept;
  /// Row k (width() values).
  const double* row(long k) const noexcept { return data_.data() + k * width_; }
  /// Value of column c of channel ch in row k.
  double at(long k, const RecordChannel& ch, int c) const noexcept {
    return data_[static_cast<size_t>(k * width_ + ch.offset + c)];
  }
  /// Channel ch of row k as a vector (a pose of a pose channel).
  Pose pose(long k, const RecordChannel& ch) const;

  /// CSV: a header line of column names, then one line per row, numbers as {:.9g}. `channels`:
  /// the channels to write, in that order (empty: all); throws cablekit::Error on an unknown
  /// name or a failed write.
  void writeCsv(std::ostream& out, const std::vector<std::string>& channels = {}) const;

 private:
  std::vector<RecordChannel> channels_;
  std::vector<double> data_;
  int width_ = 0;
  long rows_ = 0, capacity_ = 0;
};

}  // namespace cablekit
