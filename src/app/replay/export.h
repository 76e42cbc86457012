// Recorded snapshots for other tools: extended XYZ (OVITO, ASE: one block per frame, all frames
// in one file) and legacy VTK polydata (ParaView: one .vtk per frame, plus a .vtk.series file
// that gives ParaView the frame times).
//
// XYZ block:  N
//             Lattice="Lx 0 0 0 Ly 0 0 0 D" Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:
//             id:I:1:role:S:1 Time=t frame=i theta=.. u_star=.. q_tilde=.. h0=.. pbc="T F F"
//             Si x y 0 vx vy 0 r id mobile|fixed   (SI units: m, m/s; z = 0, the box D_mean deep)
//             species is an element symbol (quartz), which ASE requires; id (0..N-1) is the
//             same grain in every frame; fixed marks the floor grains.
// VTK file:   POINTS (x y 0), VERTICES (one per grain), POINT_DATA: radius, velocity (vx vy 0),
//             fixed (1 for floor grains); FIELD data TIME, THETA, Q_TILDE, H0.
#pragma once

#include <string>

#include "app/replay/trajectory.h"

namespace saltation {

/// Appends every remaining frame of the reader to one extended XYZ file; returns the frames.
long export_xyz(TrajectoryReader& reader, const std::string& path);
/// Writes dir/frame_NNNNNN.vtk per remaining frame and dir/frames.vtk.series; returns the frames.
long export_vtk(TrajectoryReader& reader, const std::string& dir);

}  // namespace saltation
