#include "common/signals.hpp"

namespace ibvs {

const char* ToString(ExtractionStatus s) {
  switch (s) {
    case ExtractionStatus::kFound:
      return "found";
    case ExtractionStatus::kCompleted:
      return "completed";
    case ExtractionStatus::kNotFound:
      return "not_found";
    case ExtractionStatus::kNoImage:
      return "no_image";
  }
  return "unknown";
}

}  // namespace ibvs
