// Grain-grain and grain-wall contacts: the per-mass spring-dashpot of the paper (supplement
// Eqs. 8-9). The acceleration of grain i is -(k xi + gamma v_n) n, whatever its mass, so the
// overlap of two free grains obeys xi'' = -2k xi - 2 gamma xi'. Variants (switchable, never
// silent): damping on the full relative velocity, and a momentum-conserving reduced mass.
#pragma once

#include <cstdint>
#include <vector>

#include "core/grains.h"
#include "core/model.h"
#include "core/neighbors.h"

namespace saltation {

/// Adds contact accelerations of all touching pairs (velocities in g are the predicted ones).
/// With `touching` (a flag per grain, zeroed by the caller), it also flags both grains of each
/// touching pair: the resting test behind h0 then needs no pass of its own over the pairs.
void add_contact_forces(const Model& model, const NeighborList& pairs, Grains& g,
                        std::uint8_t* touching = nullptr);
/// Adds the bottom- and top-wall accelerations (a wall is a grain of diameter d0 = 0 at rest).
void add_wall_forces(const Model& model, Grains& g);

/// Counts, for each grain, the grains and walls it touches (for the resting test behind h0).
void count_contacts(const Model& model, const NeighborList& pairs, const Grains& g,
                    std::vector<std::uint8_t>& count);
/// Flags (sets to 1) the grains that touch the bottom or the top wall.
void mark_wall_contacts(const Model& model, const Grains& g, std::uint8_t* touching);

/// Elastic energy stored in all contacts (J), for energy-conservation checks: sum of
/// m_eff k xi^2 / 2 per contact, with m_eff = m_i for the paper's law with equal masses.
double contact_energy(const Model& model, const NeighborList& pairs, const Grains& g);

}  // namespace saltation
