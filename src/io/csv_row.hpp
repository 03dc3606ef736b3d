// One CSV row with the fixed number formatting that keeps log.csv byte-identical for the same
// scenario and seed: %.9g, "nan" for non-finite values, no "-0".
#pragma once

#include <string>

namespace ibvs {

class CsvRow {
 public:
  CsvRow& operator<<(double v);
  CsvRow& operator<<(const char* s);
  const std::string& str() const { return line_; }

 private:
  void Separator() {
    if (!first_) line_ += ',';
    first_ = false;
  }
  std::string line_;
  bool first_ = true;
};

}  // namespace ibvs
