// The session record (record.hpp): channels of columns, rows preallocated, CSV.
#include "cablekit/session/record.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <ostream>

#include "cablekit/error.hpp"

namespace cablekit {

int SessionRecord::addChannel(std::string name, std::vector<std::string> columns) {
  if (channel(name)) throw Error("session record: channel '" + name + "' exists");
  if (rows_ > 0) throw Error("session record: channel '" + name + "' added after the first row");
  RecordChannel c{std::move(name), std::move(columns), width_};
  width_ += c.width();
  channels_.push_back(std::move(c));
  return static_cast<int>(channels_.size()) - 1;
}

void SessionRecord::reserve(long rows) {
  rows_ = 0;
  capacity_ = std::max(0L, rows);
  data_.assign(static_cast<size_t>(capacity_) * static_cast<size_t>(width_), 0.0);
}

double* SessionRecord::appendRow() noexcept {
  if (rows_ >= capacity_) return nullptr;
  double* r = data_.data() + rows_ * width_;
  std::fill(r, r + width_, 0.0);
  ++rows_;
  return r;
}

const RecordChannel* SessionRecord::channel(std::string_view name) const noexcept {
  for (const RecordChannel& c : channels_)
    if (c.name == name) return &c;
  return nullptr;
}

Pose SessionRecord::pose(long k, const RecordChannel& ch) const {
  Pose p(ch.width());
  for (int i = 0; i < ch.width(); ++i) p[i] = at(k, ch, i);
  return p;
}

void SessionRecord::writeCsv(std::ostream& out, const std::vector<std::string>& names) const {
  std::vector<const RecordChannel*> cs;
  if (names.empty())
    for (const RecordChannel& c : channels_) cs.push_back(&c);
  for (const std::string& n : names) {
    const RecordChannel* c = channel(n);
    if (!c) throw Error("session record: no channel '" + n + "'");
    cs.push_back(c);
  }
  bool first = true;
  for (const RecordChannel* c : cs)
    for (const std::string& col : c->columns) out << (first ? "" : ",") << col, first = false;
  out << "\n";
  std::string line;
  for (long k = 0; k < rows_; ++k) {
    line.clear();
    first = true;
    for (const RecordChannel* c : cs)
      for (int i = 0; i < c->width(); ++i) {
        if (!first) line += ',';
        first = false;
        fmt::format_to(std::back_inserter(line), "{:.9g}", at(k, *c, i));
      }
    line += '\n';
    out << line;
  }
  if (!out) throw Error("session record: writing the CSV failed");
}

}  // namespace cablekit
