#pragma once
// Everything tests/support offers, for a test that wants most of it.
#include "files.hpp"
#include "in_process_graph.hpp"
#include "process.hpp"
#include "scratch_dir.hpp"
#include "thread_masks.hpp"
