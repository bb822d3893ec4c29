#include "run_from_python.hpp"

#include <pybind11/stl.h>

#include <chrono>
#include <condition_variable>
#include <csignal>
#include <deque>
#include <mutex>
#include <thread>

#include "driftflow/array_exchange.hpp"
#include "session/graph_run.hpp"

namespace py = pybind11;

namespace driftflow::python {
namespace {

// A batch a sink received, copied for the calling thread's callback.
struct PendingBatch {
  std::string key;
  std::vector<double> values;
  std::uint32_t channels = 1;
  std::uint64_t first_index = 0;
  std::int64_t first_timestamp_ns = 0;
  double sample_rate_hz = 0;
  std::string unit;
  std::string label;
};

// Between the graph's threads and the calling thread. A sink waits while
// kLimit batches are queued (a slow callback slows the graph, it never
// loses a batch); `closed` lets every sink through once callbacks stop.
struct Channel {
  static constexpr std::size_t kLimit = 64;
  std::mutex mutex;
  std::condition_variable changed;  // done, or a batch queued
  std::condition_variable space;
  std::deque<PendingBatch> queue;
  bool done = false;
  bool closed = false;
};

// The numpy array is kept, not copied, until the source has read it; the
// reference is dropped with the GIL held, or left when the interpreter is
// already gone.
arrays::SourceArray source_array(const py::array_t<double, py::array::c_style>& array) {
  arrays::SourceArray a;
  a.samples = static_cast<std::size_t>(array.shape(0));
  a.channels = array.ndim() == 2 ? static_cast<std::uint32_t>(array.shape(1)) : 1u;
  a.values = array.data();
  auto* held = new py::object(array);
  a.owner = std::shared_ptr<const void>(held, [](const void* p) {
    if (!Py_IsInitialized()) return;
    py::gil_scoped_acquire acquire;
    delete static_cast<const py::object*>(p);
  });
  return a;
}

// A vector handed to numpy without a copy: the capsule owns it.
template <class T>
py::array_t<T> as_numpy(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(values));
  py::capsule free(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owned->data(), free);
}

py::dict stream_dict(arrays::CollectedStream&& stream) {
  const auto samples = static_cast<py::ssize_t>(stream.index.size());
  py::dict d;
  d["values"] =
      as_numpy(std::move(stream.values), {samples, static_cast<py::ssize_t>(stream.channels)});
  d["index"] = as_numpy(std::move(stream.index), {samples});
  d["time_s"] = as_numpy(std::move(stream.time_s), {samples});
  d["unit"] = stream.unit;
  d["label"] = stream.label;
  d["sample_rate_hz"] = stream.sample_rate_hz;
  return d;
}

py::dict batch_dict(PendingBatch&& b) {
  const auto samples = static_cast<py::ssize_t>(b.values.size() / b.channels);
  py::dict d;
  d["values"] = as_numpy(std::move(b.values), {samples, static_cast<py::ssize_t>(b.channels)});
  d["first_index"] = b.first_index;
  d["first_time_s"] = static_cast<double>(b.first_timestamp_ns) * 1e-9;
  d["sample_rate_hz"] = b.sample_rate_hz;
  d["unit"] = b.unit;
  d["label"] = b.label;
  return d;
}

// Takes every key of this run out of the exchange when the run ends,
// however it ends.
struct ExchangeCleanup {
  const PythonRun& run;
  ~ExchangeCleanup() {
    for (const auto& [key, array] : run.arrays) arrays::take(key);
    for (const auto& [key, f] : run.callbacks) arrays::remove_callback(key);
    for (const auto& key : run.sink_keys) arrays::collect(key);
  }
};

}  // namespace

py::dict run_from_python(const PyGraph& g, const PythonRun& run) {
  ExchangeCleanup cleanup{run};
  const Registry registry = registry_for(run.plugin_path);
  const auto out_dir = out_dir_for(g, run.out);
  const ResolvedGraph graph = g.resolve(registry, out_dir, run.run_overrides);
  for (const auto& [key, array] : run.arrays) arrays::offer(key, source_array(array));
  Channel channel;
  for (const auto& [key, f] : run.callbacks) {
    arrays::set_callback(key, [&channel, key = key](const Batch& batch) {
      PendingBatch p;
      p.key = key;
      const auto v = batch.values();
      p.values.assign(v.begin(), v.end());
      p.channels = batch.channels();
      p.first_index = batch.first_index();
      p.first_timestamp_ns = batch.first_timestamp_ns();
      p.sample_rate_hz = batch.sample_rate_hz();
      p.unit = batch.unit();
      p.label = batch.label();
      std::unique_lock lock(channel.mutex);
      channel.space.wait(lock,
                         [&] { return channel.queue.size() < Channel::kLimit || channel.closed; });
      if (channel.closed) return;
      channel.queue.push_back(std::move(p));
      channel.changed.notify_one();
    });
  }

  std::atomic<int> stop{0};
  GraphRunOptions options;
  options.out_dir = out_dir;
  options.overrides = run.overrides;
  options.stop_signal = &stop;
  if (run.quiet) options.log = [](const std::string&) {};
  GraphRunOutcome outcome;
  std::exception_ptr failure;
  bool interrupted = false;
  std::string callback_error;
  std::string callback_key;
  py::object callback_exception = py::none();
  {
    py::gil_scoped_release release;
    std::thread runner([&] {
      try {
        outcome = run_and_publish(graph, options);
      } catch (...) {
        failure = std::current_exception();
      }
      const std::lock_guard lock(channel.mutex);
      channel.done = true;
      channel.closed = true;  // nothing runs a callback any more
      channel.space.notify_all();
      channel.changed.notify_one();
    });
    std::unique_lock lock(channel.mutex);
    while (true) {
      channel.changed.wait_for(lock, std::chrono::milliseconds(50),
                               [&] { return channel.done || !channel.queue.empty(); });
      while (!channel.queue.empty()) {
        PendingBatch batch = std::move(channel.queue.front());
        channel.queue.pop_front();
        channel.space.notify_one();
        lock.unlock();
        {
          py::gil_scoped_acquire acquire;
          const std::string key = batch.key;
          try {
            run.callbacks.at(key)(batch_dict(std::move(batch)));
          } catch (py::error_already_set& e) {
            // The graph stops (sources first, then it drains) and run()
            // raises with the error.
            if (callback_error.empty()) {
              // The first line: the traceback is the exception's own.
              const std::string what = e.what();
              callback_error = what.substr(0, what.find("\n\nAt:"));
              callback_key = key;
              callback_exception = e.value();
            }
            stop.store(SIGINT);
          }
        }
        lock.lock();
        if (!callback_error.empty()) {
          channel.closed = true;
          channel.queue.clear();
          channel.space.notify_all();
        }
      }
      if (channel.done) break;
      lock.unlock();
      {
        py::gil_scoped_acquire acquire;
        if (PyErr_CheckSignals() != 0) {
          // KeyboardInterrupt (or another handler raising): stop and drain.
          // A second one while the graph drains changes nothing.
          PyErr_Clear();
          interrupted = true;
          stop.store(SIGINT);
        }
      }
      lock.lock();
    }
    lock.unlock();
    runner.join();
  }
  // Ctrl-C in the last moments of the run: the run is over and published;
  // say so instead of raising over its results.
  if (PyErr_CheckSignals() != 0) {
    PyErr_Clear();
    interrupted = true;
  }
  if (failure) std::rethrow_exception(failure);
  py::dict r;
  r["exit_code"] = outcome.exit_code;
  r["error"] = outcome.run.error;
  r["folder_error"] = outcome.folder_error;
  r["callback_error"] = callback_error;
  r["callback_key"] = callback_key;
  r["callback_exception"] = callback_exception;
  r["partial"] = outcome.run.partial;
  r["interrupted"] = interrupted;
  r["out"] = out_dir.string();
  py::dict streams;
  for (const auto& key : run.sink_keys) {
    if (auto stream = arrays::collect(key)) streams[py::str(key)] = stream_dict(std::move(*stream));
  }
  r["streams"] = streams;
  return r;
}

}  // namespace driftflow::python
