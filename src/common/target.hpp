// The visual target of thesis §3.8.1, the one description every module uses (the plant places
// its geoms from it, the blob extractor matches its layout, the features project its points,
// the metrics measure against its centre): a white board lying in the ground plane z_N = 0,
// centred at the N origin with its long side along n1, carrying four black discs.
#pragma once

#include <array>

#include "common/signals.hpp"

namespace ibvs {

struct TargetGeometry {
  double board_length_m = 0.8;  ///< board extent along n1, m
  double board_width_m = 0.6;   ///< board extent along n2, m
  double disc_radius_m = 0.05;  ///< radius of each black disc, m
  /// Disc centres (x_N, y_N) on z_N = 0, in the thesis §3.8.1 order — the order of the four
  /// points everywhere (extraction output, features, log.csv).
  std::array<Vec2, kNumTargetPoints> disc_centres_N{Vec2(0.25, 0.2), Vec2(-0.25, 0.2),
                                                    Vec2(-0.25, -0.2), Vec2(0.25, -0.2)};

  /// Centroid of the disc centres (x_N, y_N), m: where the desired pose is, above it at Z*.
  Vec2 centroid_N() const {
    Vec2 c = Vec2::Zero();
    for (const Vec2& p : disc_centres_N) c += p / kNumTargetPoints;
    return c;
  }
  /// The disc centres as points of N (z_N = 0), m.
  std::array<Vec3, kNumTargetPoints> points_N() const {
    std::array<Vec3, kNumTargetPoints> p;
    for (int k = 0; k < kNumTargetPoints; ++k) {
      p[k] = Vec3(disc_centres_N[k].x(), disc_centres_N[k].y(), 0.0);
    }
    return p;
  }
};

}  // namespace ibvs
