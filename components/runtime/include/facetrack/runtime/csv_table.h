// A run folder's CSV file read back by column name: the one reader behind the runner's summary,
// `facetrack report` and the tests, so none of them can take a renamed or missing column for
// another (an index that defaults to 0 would read it as stamp_ns).
//
// Inputs:  a CSV file as the recorder writes it (recorder.h): a header line, then one row per
//          sample; numbers, and free text in double quotes ("" for a quote inside), RFC 4180.
//          With `rotated`, <path>.1 (the older generation a record_cap left) is read first.
// Outputs: each column as numbers (NaN where a field is text or empty) and as text.
// Errors:  CsvError, one line naming the file (and the line, for a bad row): a file that is
//          missing or has no header, a header without a column the reader requires, and, when
//          `strict`, a row of another width than the header or a field that is no finite number.
//          Otherwise a row cut short (a file from a disk that filled, or copied while written) is
//          skipped and counted.
// No DDS and no generated code: tests and tools link it alone.
#pragma once

#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace facetrack::runtime {

class CsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CsvOptions {
  std::vector<std::string> required;  // columns the header must hold (a topic's: TopicInfo::columns)
  bool strict = false;                // refuse a bad row instead of skipping it
  bool rotated = false;               // read <path>.1 first, when it is there
};

class CsvTable {
 public:
  // Throws CsvError.
  static CsvTable read(const std::string& path, const CsvOptions& options = {});

  // A column's values, one per row; throws CsvError "<path>: no column '<name>' (...)".
  const std::vector<double>& operator[](const std::string& column) const;
  const std::vector<std::string>& text(const std::string& column) const;
  bool has(const std::string& column) const { return index_.count(column) != 0; }

  std::string path;
  std::vector<std::string> header;
  std::size_t rows = 0;
  std::size_t skipped = 0;  // rows cut short or too long, not read (never when strict)

 private:
  std::size_t column_index(const std::string& column) const;
  std::map<std::string, std::size_t> index_;
  std::vector<std::vector<double>> numbers_;
  std::vector<std::vector<std::string>> text_;
};

// The fields of one CSV line (RFC 4180 quoting); false when a quote is left open.
bool split_csv_line(const std::string& line, std::vector<std::string>& fields);

}  // namespace facetrack::runtime
