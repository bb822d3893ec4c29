#pragma once
// A batch a node holds across a checkpoint, saved as its contents: values
// and every field it is emitted with, and rebuilt from them on restore in a
// pool of the node's own, equal to the original in all of them.
#include "driftflow/batch.hpp"
#include "driftflow/state.hpp"

namespace driftflow {

void save_batch(StateWriter& out, const Batch& batch);
// Throws std::runtime_error when the saved values are not whole samples.
BatchPtr restore_batch(StateReader& in, BatchPool& pool);

}  // namespace driftflow
