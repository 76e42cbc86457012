// Where snapshots go: the renderer, a recorder, the live view. The simulation calls consume() at
// each frame time on its own thread; a sink that is slow may block there (back-pressure).
#pragma once

#include "core/snapshot.h"

namespace saltation {

class SnapshotSink {
 public:
  virtual ~SnapshotSink() = default;
  /// Takes one snapshot; may block while the sink's queue is full.
  virtual void consume(Snapshot snapshot) = 0;
  /// Called once after the last snapshot: flush, close files, join threads.
  virtual void finish() = 0;
};

}  // namespace saltation
