// The NMPC state of the §3.8.1 start, shared by the NMPC solver tests.
#pragma once

#include "control/nmpc/nmpc_model.hpp"

namespace ibvs::nmpc::testing {

/// §3.8.1 initial state: s = (0.881, 0.764, 3, 0.174), at rest.
inline State ThesisX0() {
  State x;
  x << 0.881, 0.764, 3.0, 0.174, 0.0, 0.0, 0.0;
  return x;
}

}  // namespace ibvs::nmpc::testing
