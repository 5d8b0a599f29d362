#include "vmcs/baselines/delay.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vmcs::baselines {

BianchiResult solveBianchi(int n, const BianchiParams& b) {
  if (n < 1) throw std::invalid_argument("network.delay.contenders: expected at least 1 station");
  if (b.cwMin < 1 || b.maxBackoffStage < 0 || !(b.slot > 0) || !(b.bitRate > 0))
    throw std::invalid_argument("network.delay: expected positive 802.11 parameters");
  const double W = b.cwMin;
  const int m = b.maxBackoffStage;
  auto tauOf = [&](double p) {  // Bianchi eq. (7)
    return 2.0 * (1.0 - 2.0 * p) / ((1.0 - 2.0 * p) * (W + 1.0) + p * W * (1.0 - std::pow(2.0 * p, m)));
  };
  double p = 0.0;
  if (n > 1) {
    double lo = 0.0, hi = 1.0 - 1e-12;
    for (int it = 0; it < 200; ++it) {  // g(p) = p - (1 - (1 - tau(p))^(n-1)) is increasing in p
      const double mid = 0.5 * (lo + hi);
      const double g = mid - (1.0 - std::pow(1.0 - tauOf(mid), n - 1));
      (g < 0 ? lo : hi) = mid;
    }
    p = 0.5 * (lo + hi);
  }
  BianchiResult r;
  r.p = p;
  r.tau = tauOf(p);
  const double ptr = 1.0 - std::pow(1.0 - r.tau, n);
  const double ps = n * r.tau * std::pow(1.0 - r.tau, n - 1) / ptr;
  const double header = (b.macHeaderBits + b.phyHeaderBits) / b.bitRate;
  const double payload = b.payloadBits / b.bitRate;
  const double ack = (b.ackBits + b.phyHeaderBits) / b.bitRate;
  r.successTime = header + payload + b.sifs + b.propagation + ack + b.difs + b.propagation;
  r.collisionTime = header + payload + b.difs + b.propagation;
  r.meanSlot = (1.0 - ptr) * b.slot + ptr * ps * r.successTime + ptr * (1.0 - ps) * r.collisionTime;
  r.throughput = ps * ptr * payload / r.meanSlot;
  r.oneHopDelay = n * r.meanSlot / (ptr * ps);
  return r;
}

const char* toString(DelayModel d) {
  for (const auto& [value, word] : kDelayModelNames)
    if (value == d) return word;
  return "?";
}

void DelayOptions::describe(swarm::SettingList& l) {
  using swarm::SettingRange;
  l.choice("model", model, kDelayModelNames, "centralized command delay t_onehop: none, fixed or bianchi (802.11 DCF)")
      .real("one_hop_s", fixedOneHop, "s", SettingRange::closed(0.0, 3600.0), "t_onehop for model fixed")
      .integer("contenders", contenders, "", SettingRange::closed(0, 1000000),
               "stations on the channel; 0 = UVs + station")
      .integer("cw_min", bianchi.cwMin, "slots", SettingRange::closed(1, 1 << 20),
               "W, minimum contention window (Bianchi 2000, Table II)")
      .integer("max_backoff_stage", bianchi.maxBackoffStage, "", SettingRange::closed(0, 16), "m: CW_max = 2^m W")
      .real("slot_s", bianchi.slot, "s", SettingRange::upTo(1.0), "sigma, slot time")
      .real("sifs_s", bianchi.sifs, "s", SettingRange::closed(0.0, 1.0), "SIFS")
      .real("difs_s", bianchi.difs, "s", SettingRange::closed(0.0, 1.0), "DIFS")
      .real("bit_rate_bps", bianchi.bitRate, "bit/s", SettingRange::closed(1.0, 1e12), "channel bit rate")
      .real("payload_bits", bianchi.payloadBits, "bits", SettingRange::closed(1.0, 1e9), "E[P], payload per frame");
}

double oneHopDelay(const swarm::Scenario& s) {
  const DelayOptions& d = s.options<DelayOptions>();
  switch (d.model) {
    case DelayModel::None:
      return 0.0;
    case DelayModel::Fixed:
      return d.fixedOneHop;
    case DelayModel::Bianchi:
      break;
  }
  const int n = d.contenders > 0 ? d.contenders : s.uvs.count + 1;
  return solveBianchi(n, d.bianchi).oneHopDelay;
}

}  // namespace vmcs::baselines
