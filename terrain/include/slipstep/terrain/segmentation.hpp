#pragma once
/// \file
/// Segmentation of a terrain into allowed and forbidden footholds by the contract's rules,
/// exact on the polyline (interval ends are solved for, not sampled), and the candidate
/// footholds a planner searches over.

#include <string_view>
#include <vector>

#include <slipstep/common/stop_token.hpp>
#include <slipstep/terrain/terrain.hpp>

namespace slipstep::terrain {

/// Why a stretch is forbidden. Where several apply, the first in this order is reported:
/// an explicit forbidden interval, then an obstacle on the ground, the height rule, the
/// slope rule, and last the edge margin.
enum class ForbidReason { forbidden, obstacle, height, slope, edge };

[[nodiscard]] std::string_view toString(ForbidReason r);

/// A closed x interval [from, to] (from == to for an isolated forbidden point).
struct Interval {
  double from = 0.0;
  double to = 0.0;
};

struct ForbiddenStretch {
  double from = 0.0;
  double to = 0.0;
  ForbidReason reason = ForbidReason::forbidden;
};

/// Sorted, disjoint stretches that together cover [xMin, xMax]: allowed intervals (of
/// positive length; their ends are forbidden boundaries or the profile ends) and forbidden
/// stretches (adjacent stretches differ in reason).
struct Segmentation {
  std::vector<Interval> allowed;
  std::vector<ForbiddenStretch> forbidden;
};

/// Polls \p stop once per profile segment and throws common::Cancelled once it is set.
[[nodiscard]] Segmentation segment(const Terrain& terrain, common::StopToken stop = {});

/// An upper bound of the work segment() will do, in vertex visits, counted before doing it
/// (O(vertices log profile)): every profile segment is tested against every obstacle's x
/// extent; a segment under an obstacle's extent costs 4 visits per vertex (its edge
/// intersections, and inside tests at its ends and middle), and each edge that can cross it
/// (the edge's x range over the segment, its y range reaching the profile's heights there) 4 more
/// per vertex (the two pieces it adds, each tested at a point and its middle). Taken from the
/// spec, so a terrain too costly to segment is refused before it is even validated.
[[nodiscard]] double segmentationWork(const TerrainSpec& spec);

/// Work above which a terrain is refused where it is read (io: "terrain.obstacles"): about two
/// seconds of segmentation (a vertex visit costs about 2 ns).
inline constexpr double kMaxSegmentationWork = 1e9;

/// A foothold the planner may use.
struct Candidate {
  double x = 0.0;       ///< [m]
  double y = 0.0;       ///< ground height there [m]
  double margin = 0.0;  ///< distance to the nearest end of its allowed interval [m]
};

/// A candidate must lie this far inside its allowed interval [m]. Grid points and interval
/// ends often coincide in exact arithmetic (a 0.1 m grid, 0.6 m pieces, a 0.1 m edge margin),
/// and in floating point a point may then be "inside" by 4e-15 m: a foothold that any
/// re-evaluation of its jump (rounding) moves out of the allowed set.
inline constexpr double kCandidateInset = 1e-9;

/// Candidates on the grid x = k * resolution (k integer) that lie inside an allowed interval
/// by more than kCandidateInset, ascending in x. Precondition: resolution > 0.
[[nodiscard]] std::vector<Candidate> candidates(const Terrain& terrain, const Segmentation& seg,
                                                double resolution);

/// True if x is strictly inside an allowed interval (binary search).
[[nodiscard]] bool isAllowed(const Segmentation& seg, double x);

}  // namespace slipstep::terrain
