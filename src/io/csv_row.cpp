#include "io/csv_row.hpp"

#include <cmath>
#include <cstdio>

namespace ibvs {

CsvRow& CsvRow::operator<<(double v) {
  char buf[32];
  if (std::isfinite(v)) {
    std::snprintf(buf, sizeof buf, "%.9g", v == 0.0 ? 0.0 : v);  // no "-0"
  } else {
    std::snprintf(buf, sizeof buf, "nan");
  }
  Separator();
  line_ += buf;
  return *this;
}

CsvRow& CsvRow::operator<<(const char* s) {
  Separator();
  line_ += s;
  return *this;
}

}  // namespace ibvs
