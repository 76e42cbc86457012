// Which grains form the resting bed, where its top is (h0), and which grains lie at its surface.
// physics.md: h0 is the highest centre among resting grains (frozen, or touching something and
// slower than a small speed), so that no resting grain sticks out into the wind and the wind alone
// cannot strip a bed at rest.
#pragma once

#include <cstdint>
#include <vector>

#include "core/grains.h"
#include "core/model.h"
#include "core/neighbors.h"

namespace saltation {

/// Flags the resting grains (1) among all grains.
std::vector<std::uint8_t> resting_grains(const Model& model, const NeighborList& pairs,
                                         const Grains& g);
/// The same from `touching`, the grains that touch another grain (add_contact_forces flags them
/// at the positions of g); the walls are tested here. Reuses `touching` for the result.
std::vector<std::uint8_t> resting_grains(const Model& model, const Grains& g,
                                         std::vector<std::uint8_t> touching);
/// Highest centre among resting grains (m); 0 (the wall) when none rests.
double bed_height(const Grains& g, const std::vector<std::uint8_t>& resting);
/// Mobile resting grains with no higher resting grain overlapping them in x.
std::vector<std::size_t> surface_grains(const Grains& g, const std::vector<std::uint8_t>& resting,
                                        double width);

}  // namespace saltation
