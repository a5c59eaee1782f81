// What the device transport (acquire.cpp) and the CPU reference (reference.cpp) share: the
// resolved description of one acquisition (Slab), the integer outcome of a batch of entry
// points (BatchCounts) and the one place that turns counts into R_d and AcquisitionInfo.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "lucent/acquire.hpp"
#include "lucent/sample.hpp"

namespace lucent::mc {

/// Validated options with every default resolved, and the voxel slab they describe.
struct Slab {
  AcquireOptions options;  ///< height and eta filled in
  Volume volume;
  int width() const { return options.width; }
  int height() const { return options.height; }
  int points() const { return options.width * options.height; }
  Window window() const { return Window{options.radius}; }
  double eta() const { return *options.eta; }
};

/// Validates `options` (throws InputError) and builds the slab.
Slab prepare_slab(const AcquireOptions& options);

/// Where a photon that did not leave through the window went.
enum Fate { kOutOfWindow = 0, kTransmitted = 1, kAbsorbed = 2, kLost = 3, kFates = 4 };

/// Integer outcome of the photons entering at points [first, first + count): window bins
/// [c][b][K] and fates [c][b][kFates], b = point - first.
struct BatchCounts {
  int first = 0, count = 0, K = 0;
  std::vector<std::uint32_t> tally, fate;
  std::uint64_t scattering_events = 0, null_collisions = 0;

  BatchCounts(int first_point, int points, int window_size)
      : first(first_point),
        count(points),
        K(window_size),
        tally(static_cast<std::size_t>(kChannels) * points * window_size, 0u),
        fate(static_cast<std::size_t>(kChannels) * points * kFates, 0u) {}
  std::uint32_t& bin(int c, int b, int k) { return tally[(static_cast<std::size_t>(c) * count + b) * K + k]; }
  std::uint32_t& fate_of(int c, int b, Fate f) { return fate[(static_cast<std::size_t>(c) * count + b) * kFates + f]; }
};

/// Fills a Sample from batches: R_d = count / (photons * pitch^2) (DESIGN §1.1), and sums the
/// fates into AcquisitionInfo (fractions of the photons that entered, averaged over points and
/// channels; lost photons count as absorbed).
class SampleBuilder {
 public:
  explicit SampleBuilder(const Slab& slab);
  void add(const BatchCounts& batch);
  /// The sample with its info; `stats` (optional) gets the event counters and photon totals.
  Sample finish(const std::string& device, double seconds, int batches, AcquireStats* stats);

 private:
  const Slab& slab_;
  Sample sample_;
  std::vector<float> out_map_;  // [c][point]
  std::uint64_t in_[kChannels] = {0, 0, 0}, fates_[kChannels][kFates] = {};
  std::uint64_t scattering_ = 0, nulls_ = 0;
};

/// Points per batch: about `photon_budget` photons (all channels) per batch, at least one point,
/// at most the whole sample and 64 MiB of tallies; options.batch_points when set.
int batch_points(const Slab& slab, std::uint64_t photon_budget);

}  // namespace lucent::mc
