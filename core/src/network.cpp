// PLACEHOLDER until the network work lands: every protocol yields empty neighbour sets.
#include "dener/core/network.hpp"

namespace dener::core {

void build_network(const NetworkParams&, const Vec2*, int32_t n_agents, Network& net, NetworkScratch&) {
  net.offsets.assign(static_cast<size_t>(n_agents) + 1, 0);
  net.indices.clear();
}

void network_reward(const NpParams&, const Network&, int32_t n_pursuers, double* r_np, NetworkScratch&) {
  for (int32_t i = 0; i < n_pursuers; ++i) r_np[i] = 0.0;
}

NetworkStats network_stats(const NpParams&, const Network& net, int32_t, NetworkScratch&) {
  NetworkStats s;
  s.n_edges = net.n_edges();
  return s;
}

}  // namespace dener::core
