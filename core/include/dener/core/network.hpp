// The pursuers' communication network (paper section IV-A) and the DeNeR reward R^NP (eq. 1).
//
// Nodes are all agents: pursuers 0..n_pursuers-1, then the evaders (the targets). N_i never
// contains i. CR: j in N_i iff dist(i, j) <= d_cr. kNN: the k nearest others, ties by lower
// index; all others when fewer than k exist (k >= n_agents - 1 means everybody else). Built with
// a uniform grid: near-linear in N. A distance is std::sqrt(dx*dx + dy*dy) (dist() of vec2.hpp),
// compared as is, so results equal a plain O(N^2) loop bit for bit, ties included.
//
// R^NP, `walks`: eq. 1 literally, walk counts with only the exclusions k != i and l != i, in
// sparse matrix form (A t, A A t, A A A t minus the walks i -> j -> i -> l); `shortest`: c_h for
// the fewest hops h <= hops from i to a target, else 0. Both O(edges). Positions must be finite.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "dener/core/config.hpp"
#include "dener/core/grid.hpp"
#include "dener/core/vec2.hpp"

namespace dener::core {

// Directed neighbour sets in CSR form: N_i = indices[offsets[i] .. offsets[i+1]).
// CR sets are in increasing index; kNN sets in increasing (distance, index).
struct Network {
  std::vector<int32_t> offsets;  // n_agents + 1
  std::vector<int32_t> indices;

  int32_t n_nodes() const { return offsets.empty() ? 0 : static_cast<int32_t>(offsets.size()) - 1; }
  int64_t n_edges() const { return static_cast<int64_t>(indices.size()); }
};

struct NetworkParams {
  Protocol protocol = Protocol::knn;
  double d_cr = 1.0;
  int32_t knn_k = 2;
};

// Reusable buffers so that building a network every step does not allocate (every vector only
// grows; after the first calls at a given size and density nothing is allocated).
struct NetworkScratch {
  SpatialGrid grid;
  std::vector<int64_t> walk1, walk2, walk3;  // per-node walk counts, eq. 1 matrix form
  std::vector<int32_t> hops_to_target;        // BFS distances for the shortest semantics
  std::vector<int32_t> queue;                 // fill cursors of the transposed graph
  std::vector<std::pair<double, int32_t>> candidates;  // kNN: (distance, index) of one agent
  // Dense graphs: the transposed graph (in-edges, sources ascending) and a per-node stamp, to
  // count the reciprocal edges i -> j -> i that eq. 1's k != i exclusion removes (term 3).
  std::vector<int32_t> in_offsets, in_indices, stamp;
  std::vector<double> r_np;  // network_stats' per-pursuer rewards
  // Agents reordered by grid cell (order[m] is the agent at slot m), so that neighbour queries
  // read contiguous memory at large N; CR sets are gathered per slot in segment_indices.
  std::vector<int32_t> order, segment_start, segment_indices;
  std::vector<Vec2> ordered_pos;
};

// Rebuild `net` for the agents at pos[0..n_agents).
void build_network(const NetworkParams& params, const Vec2* pos, int32_t n_agents, Network& net,
                   NetworkScratch& scratch);

struct NpParams {
  int32_t hops = 3;  // 1..3 terms / hops (World validates; other values are clamped to 0..3)
  NpSemantics semantics = NpSemantics::walks;
  std::array<double, 3> weights = {1.0, 0.7, 0.4};
};

// R^NP for every pursuer into r_np[0..n_pursuers). Agents with index >= n_pursuers are targets.
void network_reward(const NpParams& params, const Network& net, int32_t n_pursuers, double* r_np,
                    NetworkScratch& scratch);

struct NetworkStats {
  int64_t n_edges = 0;
  double mean_degree = 0.0;
  double reach_share = 0.0;  // share of pursuers with a target within `hops` hops
  double mean_r_np = 0.0;
};

NetworkStats network_stats(const NpParams& params, const Network& net, int32_t n_pursuers,
                           NetworkScratch& scratch);

}  // namespace dener::core
