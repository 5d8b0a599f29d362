#include "vmcs/swarm/fault_injector.hpp"

#include <cmath>
#include <random>

namespace vmcs::swarm {

FaultInjector::FaultInjector(const FaultOptions& o, std::uint64_t seed, int numUvs, double dt, bool crashes)
    : o_(o), dt_(dt), on_(o.any() || crashes) {
  if (!on_) return;
  const auto n = static_cast<std::size_t>(numUvs);
  failed_.assign(n, 0);
  scheduled_ = o_.scheduledFailures(numUvs);
  believed_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    failureRng_.push_back(makeStream(seed, streams::kFailures, i));
    lossRng_.push_back(makeStream(seed, streams::kBroadcastLoss, i));
    positionRng_.push_back(makeStream(seed, streams::kPositionError, i));
  }
}

void FaultInjector::stop(std::size_t i, std::vector<UvState>& uvs, int& count) {
  if (failed_[i] != 0) return;
  failed_[i] = 1;
  ++count;
  lostLoad_ += uvs[i].load;  // accounted, never silently vanished (the ledger's lost)
  uvs[i].load = 0.0;
  uvs[i].velocity = Vec3::Zero();
}

void FaultInjector::crash(std::size_t i, std::vector<UvState>& uvs) { stop(i, uvs, crashedCount_); }

void FaultInjector::failDue(double t, std::vector<UvState>& uvs) {
  auto fail = [&](std::size_t i) { stop(i, uvs, failedCount_); };
  while (nextScheduled_ < scheduled_.size() && scheduled_[nextScheduled_].first <= t + 1e-9)
    fail(static_cast<std::size_t>(scheduled_[nextScheduled_++].second));
  const double rate = o_.failureRate;
  if (rate > 0.0) {
    const double p = -std::expm1(-rate * dt_);  // 1 - exp(-rate tau)
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (std::size_t i = 0; i < uvs.size(); ++i) {
      if (failed_[i] == 0 && u(failureRng_[i]) < p) fail(i);
    }
  }
}

void FaultInjector::believe(std::span<const Vec3> positions) {
  const double sd = o_.positionErrorStd;
  std::normal_distribution<double> e(0.0, sd > 0.0 ? sd : 1.0);
  for (std::size_t i = 0; i < positions.size(); ++i) {
    believed_[i] = positions[i];
    if (sd > 0.0 && failed_[i] == 0) {
      const double ex = e(positionRng_[i]);  // one draw per statement: a fixed order
      const double ey = e(positionRng_[i]);
      const double ez = e(positionRng_[i]);
      believed_[i] += Vec3(ex, ey, ez);
    }
  }
}

void FaultInjector::filter(std::span<const std::size_t> offs, std::span<const int> ids, std::span<const double> dist2) {
  const std::size_t n = failed_.size();
  // The real graph without failed UVs (they relay nothing), then what each UV heard of it.
  graphOffsets_.assign(n + 1, 0);
  graphIds_.clear();
  heardOffsets_.assign(n + 1, 0);
  heardIds_.clear();
  heardDist2_.clear();
  const double loss = o_.messageLoss;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (failed_[i] == 0) {
      for (std::size_t k = offs[i]; k < offs[i + 1]; ++k) {
        const int j = ids[k];
        if (failed_[static_cast<std::size_t>(j)] != 0) continue;
        graphIds_.push_back(j);
        if (loss > 0.0 && u(lossRng_[i]) < loss) {
          ++broadcastsLost_;
          continue;
        }
        heardIds_.push_back(j);
        heardDist2_.push_back(dist2[k]);
      }
    }
    graphOffsets_[i + 1] = graphIds_.size();
    heardOffsets_[i + 1] = heardIds_.size();
  }
}

}  // namespace vmcs::swarm
