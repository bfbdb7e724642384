#pragma once
// CSV files of a run (steps.csv, partitions.csv, ...): column names carry their units
// ("kerf_width_um", "time_s"); doubles are written with the shortest text that reads
// back to the same bits. Rows are appended and flushed one at a time, so a crash leaves
// only complete rows; a resumed run re-opens the file, checks the header and drops rows
// written after its checkpoint (so a resumed run ends with the same bytes).
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "kerf/platform/files.hpp"  // platform::writeFileAtomic, platform::readFile

namespace kerf::output {

/// A CSV file that cannot be opened, written, or parsed; the message names the file
/// (and the line where there is one).
struct CsvError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// One cell value of a row: a number or a string. Strings are referenced, not copied,
/// so a row is built from temporaries without allocating.
class CsvValue {
 public:
  CsvValue(double v) : kind_(Kind::Real), real_(v) {}  // NOLINT: implicit on purpose
  CsvValue(float v) : kind_(Kind::Real), real_(v) {}   // NOLINT
  template <std::integral T>
  CsvValue(T v) : kind_(Kind::Integer), integer_(static_cast<std::int64_t>(v)) {}  // NOLINT
  CsvValue(std::string_view s) : kind_(Kind::Text), text_(s) {}                    // NOLINT
  CsvValue(const char* s) : kind_(Kind::Text), text_(s) {}                         // NOLINT
  CsvValue(const std::string& s) : kind_(Kind::Text), text_(s) {}                  // NOLINT
  /// A number written with `significantDigits` significant digits (printf's %.Ng), for
  /// tables meant to be read by people rather than read back bit-exact.
  static CsvValue rounded(double v, int significantDigits) {
    CsvValue c(v);
    c.kind_ = Kind::Rounded;
    c.digits_ = significantDigits;
    return c;
  }

  /// Appends the CSV text of this value (quoted where RFC 4180 needs it) to `out`.
  void appendTo(std::string& out) const;

 private:
  enum class Kind { Real, Integer, Text, Rounded };
  Kind kind_;
  int digits_ = 0;  // Rounded only
  double real_ = 0.0;
  std::int64_t integer_ = 0;
  std::string_view text_;
};

/// kerf's one CSV writer. Writes a CSV file row by row: each completed row goes to the
/// file in one write() call (no stdio buffering), so after a crash the file holds whole
/// rows only. Or, made by inMemory(), builds the text of a whole table, for a file that
/// is replaced atomically (writeFileAtomic) once complete (sweep.csv, grains.csv).
class CsvWriter {
 public:
  /// Creates (or truncates) `file` and writes the header line.
  CsvWriter(const std::filesystem::path& file, std::vector<std::string> columns);
  /// A table held in memory (header included), read with text(); `name` names it in errors.
  static CsvWriter inMemory(std::vector<std::string> columns, std::filesystem::path name);
  /// The text written so far: the whole table (inMemory() only; empty for a file).
  const std::string& text() const { return text_; }
  /// Re-opens an existing file for appending (resume). The header must equal `columns`
  /// (CsvError otherwise, naming both). A trailing incomplete line (a crash mid-row) is
  /// dropped. A missing or empty file is created with the header.
  static CsvWriter append(const std::filesystem::path& file, std::vector<std::string> columns);
  /// As append(), then keeps only the first `keepRows` data rows (those written up to the
  /// checkpoint); throws CsvError when the file holds fewer.
  static CsvWriter resume(const std::filesystem::path& file, std::vector<std::string> columns,
                          std::size_t keepRows);
  /// As append(), then keeps data rows up to (not including) the first whose `column`
  /// exceeds `maxValue` (e.g. step <= the checkpoint's step).
  static CsvWriter resumeUpTo(const std::filesystem::path& file, std::vector<std::string> columns,
                              std::string_view column, double maxValue);

  CsvWriter(CsvWriter&& other) noexcept;
  CsvWriter& operator=(CsvWriter&& other) noexcept;
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  ~CsvWriter();

  /// Writes one complete row; throws CsvError if its size differs from the header's.
  void writeRow(std::initializer_list<CsvValue> values);
  /// Cell-at-a-time form of writeRow: add() each cell, then endRow() writes the row.
  CsvWriter& add(const CsvValue& value);
  void endRow();
  /// fsync: the rows written so far survive a power loss too (a crash needs no sync).
  void sync();

  const std::vector<std::string>& columns() const { return columns_; }
  const std::filesystem::path& path() const { return path_; }
  /// Data rows in the file (those kept on resume plus those written since).
  std::size_t rowCount() const { return rows_; }

 private:
  CsvWriter() = default;
  // The file cut to `kept` (its first `rows` data rows, a prefix of `text`), for appending.
  static CsvWriter reopen(const std::filesystem::path& file, std::vector<std::string> columns,
                          const std::string& text, const std::string& kept, std::size_t rows);
  void openAppend();
  void writeLine();  // writes line_ + '\n'

  std::filesystem::path path_;
  std::vector<std::string> columns_;
  int fd_ = -1;
  bool inMemory_ = false;
  std::string text_;  // inMemory() only
  std::string line_;  // the row being built, reused (no allocation once warm)
  std::size_t cellsInLine_ = 0;
  std::size_t rows_ = 0;
};

/// A CSV file read back into columns by name (for `kerf report` and tests).
class CsvReader {
 public:
  /// Reads and parses `file`; throws CsvError (file:line) on a malformed file: a row with
  /// a different number of cells than the header, an unterminated quote, no header.
  explicit CsvReader(const std::filesystem::path& file);
  /// Parses CSV text; `source` names it in error messages.
  static CsvReader fromString(std::string_view text, std::string source = "<string>");

  const std::vector<std::string>& columns() const { return columns_; }
  bool hasColumn(std::string_view name) const;
  std::size_t rowCount() const { return rows_; }
  /// The column as numbers; throws CsvError for an unknown column (listing the known
  /// ones) or a cell that is not a number (naming row and text).
  std::vector<double> numbers(std::string_view name) const;
  /// The column as text, exactly as stored (quotes removed).
  const std::vector<std::string>& strings(std::string_view name) const;
  double number(std::size_t row, std::string_view name) const;
  const std::string& text(std::size_t row, std::string_view name) const;

 private:
  CsvReader() = default;
  std::size_t index(std::string_view name) const;
  std::string source_;
  std::vector<std::string> columns_;
  std::vector<std::vector<std::string>> cells_;  // [column][row]
  std::size_t rows_ = 0;
};

/// Parses a whole string as a double (strtod rules, "nan"/"inf" included); false when
/// the text is empty or has trailing characters.
bool parseDouble(std::string_view text, double& out);
/// Shortest decimal text that reads back to exactly `value` (std::to_chars).
void appendDouble(std::string& out, double value);

}  // namespace kerf::output
