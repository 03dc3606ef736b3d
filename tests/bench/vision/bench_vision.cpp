// Blob extraction per frame (thesis §4.3.2, Alg. 1–3) at 640×480, 700×700 and 2800×2800 with
// the same field of view (fx = 2000 px × width / 2800), the board seen from 1, 2 and 3 m with a
// mild tilt. Variants: ExtractTargetPoints (stateless, allocates per call), BlobExtractor::Extract
// (full-image search, buffers reused), BlobTracker::Update (window around the last board), and
// the tracker on BGRA input (what an OSMesa renderer delivers).
#include <benchmark/benchmark.h>

#include <map>
#include <opencv2/imgproc.hpp>
#include <string>

#include "support/synthetic_target.hpp"
#include "vision/blob_extractor.hpp"

namespace ibvs::vision {
namespace {

using test::CameraPose;
using test::GroundDisc;
using test::ProjectedDiscCentroidPx;
using test::ProjectGroundPoint;
using test::RenderSyntheticTarget;
using test::SyntheticScene;

struct Frame {
  cv::Mat gray, bgra;
};

const Frame& GetFrame(int w, int h, double height_m) {
  static std::map<std::string, Frame> cache;
  const std::string key =
      std::to_string(w) + "x" + std::to_string(h) + "@" + std::to_string(height_m);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const CameraIntrinsics K = ThesisFieldOfView(w, h);
  CameraPose pose;
  pose.R_NC = RotationFromEuler({0.08, -0.1, 0.35});
  const Vec3 d = pose.R_NC.col(2);
  pose.p_NC_N = Vec3(0.05, -0.03, 0.0) - (height_m / d.z()) * d;
  SyntheticScene scene;
  scene.supersample = w > 1000 ? 2 : 3;
  Frame f;
  RenderSyntheticTarget(K, pose, scene, &f.gray);
  cv::cvtColor(f.gray, f.bgra, cv::COLOR_GRAY2BGRA);
  return cache[key] = f;
}

void Check(benchmark::State& state, const TargetPointsPx& p) {
  if (p.status != ExtractionStatus::kFound) state.SkipWithError("target not found");
}

void BM_Stateless(benchmark::State& state, int w, int h, double hm) {
  const Frame& f = GetFrame(w, h, hm);
  for (auto _ : state) {
    const TargetPointsPx p = ExtractTargetPoints(f.gray);
    benchmark::DoNotOptimize(p);
    Check(state, p);
  }
}

void BM_FullSearch(benchmark::State& state, int w, int h, double hm) {
  const Frame& f = GetFrame(w, h, hm);
  BlobExtractor ex;
  for (auto _ : state) {
    const TargetPointsPx p = ex.Extract(f.gray);
    benchmark::DoNotOptimize(p);
    Check(state, p);
  }
}

void BM_Tracker(benchmark::State& state, int w, int h, double hm, bool bgra) {
  const Frame& f = GetFrame(w, h, hm);
  const cv::Mat& img = bgra ? f.bgra : f.gray;
  BlobTracker tr;
  tr.Update(img);  // acquire
  for (auto _ : state) {
    const TargetPointsPx p = tr.Update(img);
    benchmark::DoNotOptimize(p);
    Check(state, p);
  }
  if (!tr.last_used_roi()) state.SkipWithError("tracker did not use its window");
}

int Register() {
  const int sizes[3][2] = {{640, 480}, {700, 700}, {2800, 2800}};
  for (const auto& s : sizes) {
    for (double hm : {1.0, 2.0, 3.0}) {
      const std::string tag = std::to_string(s[0]) + "x" + std::to_string(s[1]) + "/h" +
                              std::to_string(static_cast<int>(hm)) + "m";
      auto cfg = [](benchmark::internal::Benchmark* b) {
        b->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);
      };
      cfg(benchmark::RegisterBenchmark(("Stateless/" + tag).c_str(), BM_Stateless, s[0], s[1], hm));
      cfg(benchmark::RegisterBenchmark(("FullSearch/" + tag).c_str(), BM_FullSearch, s[0], s[1],
                                       hm));
      cfg(benchmark::RegisterBenchmark(("Tracker/" + tag).c_str(), BM_Tracker, s[0], s[1], hm,
                                       false));
      cfg(benchmark::RegisterBenchmark(("TrackerBGRA/" + tag).c_str(), BM_Tracker, s[0], s[1], hm,
                                       true));
    }
  }
  return 0;
}
const int kRegistered = Register();

}  // namespace
}  // namespace ibvs::vision

BENCHMARK_MAIN();
