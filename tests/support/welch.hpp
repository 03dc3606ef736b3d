// Test helper: radix-2 FFT and a streaming Welch PSD estimator (Hann windows, 50 % overlap,
// averaged periodograms). One-sided PSD per Hz: P(f_k) = 2 |X_k|² / (fs Σ w²), 0 < k < N/2.
#pragma once

#include <cmath>
#include <complex>
#include <cstddef>
#include <vector>

namespace ibvs::test {

/// In-place iterative radix-2 decimation-in-time FFT; x.size() must be a power of two.
inline void Fft(std::vector<std::complex<double>>& x) {
  const std::size_t n = x.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {  // bit-reversal permutation
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(x[i], x[j]);
  }
  const double pi = std::acos(-1.0);
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::complex<double> wl = std::polar(1.0, -2.0 * pi / static_cast<double>(len));
    for (std::size_t i = 0; i < n; i += len) {
      std::complex<double> w = 1.0;
      for (std::size_t k = 0; k < len / 2; ++k) {
        const std::complex<double> u = x[i + k];
        const std::complex<double> v = x[i + k + len / 2] * w;
        x[i + k] = u + v;
        x[i + k + len / 2] = u - v;
        w *= wl;
      }
    }
  }
}

class WelchPsd {
 public:
  WelchPsd(std::size_t segment, double fs_hz)
      : n_(segment),
        fs_(fs_hz),
        window_(segment),
        buf_(segment),
        acc_(segment / 2 + 1, 0.0),
        work_(segment) {
    const double pi = std::acos(-1.0);
    for (std::size_t i = 0; i < n_; ++i) {  // periodic Hann
      window_[i] = 0.5 * (1.0 - std::cos(2.0 * pi * static_cast<double>(i) / n_));
      wsum2_ += window_[i] * window_[i];
    }
  }

  void Add(double x) {
    buf_[fill_++] = x;
    if (fill_ < n_) return;
    Periodogram();
    // 50 % overlap: keep the second half as the next segment's first half.
    for (std::size_t i = 0; i < n_ / 2; ++i) buf_[i] = buf_[i + n_ / 2];
    fill_ = n_ / 2;
  }

  std::size_t segments() const { return segments_; }
  double frequency_hz(std::size_t k) const { return static_cast<double>(k) * fs_ / n_; }
  std::size_t bins() const { return acc_.size(); }
  /// One-sided PSD estimate at bin k (0 < k < N/2), (unit)² / Hz.
  double psd_per_hz(std::size_t k) const {
    return 2.0 * acc_[k] / (static_cast<double>(segments_) * fs_ * wsum2_);
  }

 private:
  void Periodogram() {
    // Remove the segment mean (the process is zero-mean; this only suppresses DC leakage).
    double mean = 0.0;
    for (double v : buf_) mean += v;
    mean /= static_cast<double>(n_);
    for (std::size_t i = 0; i < n_; ++i) work_[i] = (buf_[i] - mean) * window_[i];
    Fft(work_);
    for (std::size_t k = 0; k < acc_.size(); ++k) acc_[k] += std::norm(work_[k]);
    ++segments_;
  }

  std::size_t n_;
  double fs_;
  std::vector<double> window_;
  std::vector<double> buf_;
  std::vector<double> acc_;
  std::vector<std::complex<double>> work_;
  double wsum2_ = 0.0;
  std::size_t fill_ = 0;
  std::size_t segments_ = 0;
};

}  // namespace ibvs::test
