#include "kerf/output/table.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>

#include "kerf/platform/fault.hpp"

namespace kerf::output {

namespace {

bool needsQuotes(std::string_view s) {
  return s.empty() || s.find_first_of(",\"\r\n") != std::string_view::npos ||
         (!s.empty() && (s.front() == ' ' || s.back() == ' '));
}

void appendText(std::string& out, std::string_view s) {
  if (!needsQuotes(s)) {
    out.append(s);
    return;
  }
  out.push_back('"');
  for (char c : s) {
    if (c == '"') out.push_back('"');  // RFC 4180: a quote inside quotes is doubled
    out.push_back(c);
  }
  out.push_back('"');
}

// One CSV record of a text: its cells, the offset just past its line end, and whether
// that line end was present (a crash can leave the last record cut short).
struct Record {
  std::vector<std::string> cells;
  std::size_t end = 0;
  bool complete = false;
  int line = 0;  // 1-based line where the record starts
};

// An unterminated quote runs to the end of the text: that record is incomplete.
std::vector<Record> scanRecords(std::string_view text) {
  std::vector<Record> records;
  std::size_t i = 0;
  int line = 1;
  while (i < text.size()) {
    Record rec;
    rec.line = line;
    std::string cell;
    bool quoted = false;
    bool sawQuote = false;
    bool done = false;
    while (i < text.size() && !done) {
      const char c = text[i];
      if (quoted) {
        if (c == '"') {
          if (i + 1 < text.size() && text[i + 1] == '"') {
            cell.push_back('"');
            i += 2;
            continue;
          }
          quoted = false;
        } else {
          if (c == '\n') ++line;
          cell.push_back(c);
        }
        ++i;
        continue;
      }
      switch (c) {
        case '"':
          quoted = true;
          sawQuote = true;
          break;
        case ',':
          rec.cells.push_back(std::move(cell));
          cell.clear();
          break;
        case '\r':
          break;  // tolerate CRLF line ends
        case '\n':
          ++line;
          done = true;
          rec.complete = true;
          break;
        default:
          cell.push_back(c);
      }
      ++i;
    }
    rec.cells.push_back(std::move(cell));
    rec.end = i;
    // A blank line (e.g. a trailing one) is no record; an empty text cell is written
    // quoted, so a one-column row holding "" is still seen.
    if (!(rec.cells.size() == 1 && rec.cells[0].empty() && !sawQuote)) {
      records.push_back(std::move(rec));
    }
  }
  return records;
}

std::string joinColumns(const std::vector<std::string>& columns) {
  return fmt::format("{}", fmt::join(columns, ", "));
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Numbers

void appendDouble(std::string& out, double value) {
  char buf[32];
  // Shortest round-trip form (C++17 to_chars without precision): reads back bit-exact.
  const auto res = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, res.ptr);
}

bool parseDouble(std::string_view text, double& out) {
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
  if (text.empty()) return false;
  // strtod needs a terminated string; cells are short, so a small local copy is fine.
  char buf[64];
  if (text.size() >= sizeof buf) return false;
  std::memcpy(buf, text.data(), text.size());
  buf[text.size()] = '\0';
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(buf, &end);
  if (end != buf + text.size()) return false;
  out = v;
  return true;
}

void CsvValue::appendTo(std::string& out) const {
  switch (kind_) {
    case Kind::Real:
      appendDouble(out, real_);
      break;
    case Kind::Integer: {
      char buf[24];
      const auto res = std::to_chars(buf, buf + sizeof buf, integer_);
      out.append(buf, res.ptr);
      break;
    }
    case Kind::Text:
      appendText(out, text_);
      break;
    case Kind::Rounded: {
      char buf[48];
      const auto res =
          std::to_chars(buf, buf + sizeof buf, real_, std::chars_format::general, digits_);
      out.append(buf, res.ptr);
      break;
    }
  }
}

// ---------------------------------------------------------------------------------------
// CsvWriter

CsvWriter::CsvWriter(const std::filesystem::path& file, std::vector<std::string> columns)
    : path_(file), columns_(std::move(columns)) {
  if (columns_.empty()) throw CsvError("CSV '" + path_.string() + "': no columns given");
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw CsvError(platform::systemError("cannot create CSV", path_));
  platform::faultPoint(path_);
  for (const auto& c : columns_) add(CsvValue(c));
  // The header is not a data row.
  writeLine();
  rows_ = 0;
}

CsvWriter CsvWriter::inMemory(std::vector<std::string> columns, std::filesystem::path name) {
  if (columns.empty()) throw CsvError("CSV '" + name.string() + "': no columns given");
  CsvWriter w;
  w.path_ = std::move(name);
  w.columns_ = std::move(columns);
  w.inMemory_ = true;
  for (const auto& c : w.columns_) w.add(CsvValue(c));
  w.writeLine();
  w.rows_ = 0;
  return w;
}

CsvWriter CsvWriter::append(const std::filesystem::path& file, std::vector<std::string> columns) {
  return resume(file, std::move(columns), static_cast<std::size_t>(-1));
}

namespace {

// Shared by append/resume: checks the header and returns the bytes to keep and the number
// of data rows they hold. `keep(rowIndex, cells)` says whether a complete row is kept;
// the first false ends the kept prefix.
template <class Keep>
std::pair<std::string, std::size_t> keptPrefix(const std::filesystem::path& file,
                                               const std::vector<std::string>& columns,
                                               const std::string& text, Keep keep) {
  const auto records = scanRecords(text);
  if (records.empty() || !records[0].complete) return {std::string(), 0};  // no header yet
  if (records[0].cells != columns) {
    throw CsvError("CSV '" + file.string() + "': header [" + joinColumns(records[0].cells) +
                   "] does not match the expected [" + joinColumns(columns) + "]");
  }
  std::size_t end = records[0].end;
  std::size_t rows = 0;
  for (std::size_t r = 1; r < records.size(); ++r) {
    const Record& rec = records[r];
    if (!rec.complete) break;  // cut short by a crash: dropped
    if (rec.cells.size() != columns.size()) {
      throw CsvError("CSV '" + file.string() + "' line " + std::to_string(rec.line) + ": " +
                     std::to_string(rec.cells.size()) + " cells, header has " +
                     std::to_string(columns.size()));
    }
    if (!keep(rows, rec.cells)) break;
    end = rec.end;
    ++rows;
  }
  return {text.substr(0, end), rows};
}

}  // namespace

CsvWriter CsvWriter::reopen(const std::filesystem::path& file, std::vector<std::string> columns,
                            const std::string& text, const std::string& kept, std::size_t rows) {
  if (kept.empty()) return CsvWriter(file, std::move(columns));
  if (kept.size() != text.size()) platform::writeFileAtomic(file, kept);
  CsvWriter w;
  w.path_ = file;
  w.columns_ = std::move(columns);
  w.rows_ = rows;
  w.openAppend();
  return w;
}

CsvWriter CsvWriter::resume(const std::filesystem::path& file, std::vector<std::string> columns,
                            std::size_t keepRows) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec) || std::filesystem::file_size(file, ec) == 0) {
    if (keepRows != static_cast<std::size_t>(-1) && keepRows > 0) {
      throw CsvError("CSV '" + file.string() + "': cannot resume with " + std::to_string(keepRows) +
                     " rows, the file is missing or empty");
    }
    return CsvWriter(file, std::move(columns));
  }
  const std::string text = platform::readFile(file);
  auto [prefix, rows] =
      keptPrefix(file, columns, text, [&](std::size_t row, const auto&) { return row < keepRows; });
  if (keepRows != static_cast<std::size_t>(-1) && rows < keepRows) {
    throw CsvError("CSV '" + file.string() + "': cannot resume with " + std::to_string(keepRows) +
                   " rows, the file holds only " + std::to_string(rows) + " complete rows");
  }
  return reopen(file, std::move(columns), text, prefix, rows);
}

CsvWriter CsvWriter::resumeUpTo(const std::filesystem::path& file, std::vector<std::string> columns,
                                std::string_view column, double maxValue) {
  std::size_t col = columns.size();
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == column) col = i;
  }
  if (col == columns.size()) {
    throw CsvError("CSV '" + file.string() + "': no column '" + std::string(column) +
                   "' to resume by; columns are [" + joinColumns(columns) + "]");
  }
  std::error_code ec;
  if (!std::filesystem::exists(file, ec) || std::filesystem::file_size(file, ec) == 0) {
    return CsvWriter(file, std::move(columns));
  }
  const std::string text = platform::readFile(file);
  auto [prefix, rows] =
      keptPrefix(file, columns, text, [&](std::size_t row, const std::vector<std::string>& cells) {
        double v = 0.0;
        if (!parseDouble(cells[col], v)) {
          throw CsvError("CSV '" + file.string() + "' data row " + std::to_string(row + 1) + ": '" +
                         cells[col] + "' in column '" + std::string(column) + "' is not a number");
        }
        return v <= maxValue;
      });
  return reopen(file, std::move(columns), text, prefix, rows);
}

void CsvWriter::openAppend() {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) throw CsvError(platform::systemError("cannot open CSV for appending", path_));
}

CsvWriter::CsvWriter(CsvWriter&& other) noexcept
    : path_(std::move(other.path_)),
      columns_(std::move(other.columns_)),
      fd_(std::exchange(other.fd_, -1)),
      inMemory_(other.inMemory_),
      text_(std::move(other.text_)),
      line_(std::move(other.line_)),
      cellsInLine_(other.cellsInLine_),
      rows_(other.rows_) {}

CsvWriter& CsvWriter::operator=(CsvWriter&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(other.path_);
    columns_ = std::move(other.columns_);
    fd_ = std::exchange(other.fd_, -1);
    inMemory_ = other.inMemory_;
    text_ = std::move(other.text_);
    line_ = std::move(other.line_);
    cellsInLine_ = other.cellsInLine_;
    rows_ = other.rows_;
  }
  return *this;
}

CsvWriter::~CsvWriter() {
  if (fd_ >= 0) ::close(fd_);
}

CsvWriter& CsvWriter::add(const CsvValue& value) {
  if (cellsInLine_ > 0) line_.push_back(',');
  value.appendTo(line_);
  ++cellsInLine_;
  return *this;
}

void CsvWriter::endRow() {
  if (cellsInLine_ != columns_.size()) {
    const std::size_t got = cellsInLine_;
    line_.clear();
    cellsInLine_ = 0;
    throw CsvError("CSV '" + path_.string() + "': row with " + std::to_string(got) +
                   " cells, header has " + std::to_string(columns_.size()));
  }
  writeLine();
}

void CsvWriter::writeRow(std::initializer_list<CsvValue> values) {
  for (const auto& v : values) add(v);
  endRow();
}

void CsvWriter::writeLine() {
  line_.push_back('\n');
  // One write() per row: the kernel has the whole row before we return, so a crash of
  // this process cannot leave half a row behind.
  if (inMemory_) text_ += line_;
  const bool ok = inMemory_ || (fd_ >= 0 && platform::writeAll(fd_, line_.data(), line_.size()));
  line_.clear();
  cellsInLine_ = 0;
  if (!ok) throw CsvError(platform::systemError("cannot write CSV", path_));
  if (!inMemory_) platform::faultPoint(path_);
  ++rows_;
}

void CsvWriter::sync() {
  if (fd_ >= 0 && ::fsync(fd_) != 0)
    throw CsvError(platform::systemError("cannot fsync CSV", path_));
}

// ---------------------------------------------------------------------------------------
// CsvReader

CsvReader::CsvReader(const std::filesystem::path& file) {
  std::string text;
  try {
    text = platform::readFile(file);
  } catch (const std::runtime_error& e) {
    throw CsvError(e.what());
  }
  *this = fromString(text, file.string());
}

CsvReader CsvReader::fromString(std::string_view text, std::string source) {
  CsvReader r;
  r.source_ = std::move(source);
  auto records = scanRecords(text);
  if (records.empty()) throw CsvError("CSV '" + r.source_ + "': empty, no header line");
  r.columns_ = std::move(records[0].cells);
  r.cells_.assign(r.columns_.size(), {});
  for (std::size_t i = 1; i < records.size(); ++i) {
    Record& rec = records[i];
    if (rec.cells.size() != r.columns_.size()) {
      throw CsvError("CSV '" + r.source_ + "' line " + std::to_string(rec.line) + ": " +
                     std::to_string(rec.cells.size()) + " cells, header has " +
                     std::to_string(r.columns_.size()) +
                     (rec.complete ? "" : " (the last line is cut short)"));
    }
    for (std::size_t c = 0; c < rec.cells.size(); ++c)
      r.cells_[c].push_back(std::move(rec.cells[c]));
  }
  r.rows_ = records.size() - 1;
  return r;
}

bool CsvReader::hasColumn(std::string_view name) const {
  for (const auto& c : columns_) {
    if (c == name) return true;
  }
  return false;
}

std::size_t CsvReader::index(std::string_view name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (columns_[i] == name) return i;
  }
  throw CsvError("CSV '" + source_ + "': no column '" + std::string(name) + "'; columns are [" +
                 joinColumns(columns_) + "]");
}

std::vector<double> CsvReader::numbers(std::string_view name) const {
  const auto& col = cells_[index(name)];
  std::vector<double> out(col.size());
  for (std::size_t r = 0; r < col.size(); ++r) {
    if (!parseDouble(col[r], out[r])) {
      throw CsvError("CSV '" + source_ + "' data row " + std::to_string(r + 1) + ", column '" +
                     std::string(name) + "': '" + col[r] + "' is not a number");
    }
  }
  return out;
}

const std::vector<std::string>& CsvReader::strings(std::string_view name) const {
  return cells_[index(name)];
}

double CsvReader::number(std::size_t row, std::string_view name) const {
  const std::string& s = text(row, name);
  double v = 0.0;
  if (!parseDouble(s, v)) {
    throw CsvError("CSV '" + source_ + "' data row " + std::to_string(row + 1) + ", column '" +
                   std::string(name) + "': '" + s + "' is not a number");
  }
  return v;
}

const std::string& CsvReader::text(std::size_t row, std::string_view name) const {
  const auto& col = cells_[index(name)];
  if (row >= col.size()) {
    throw CsvError("CSV '" + source_ + "': row " + std::to_string(row) + " out of range (" +
                   std::to_string(col.size()) + " rows)");
  }
  return col[row];
}

}  // namespace kerf::output
