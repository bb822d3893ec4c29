// fit_arma_grid (arma_fit.hpp): which searches each candidate of the grid
// gets, and in what order.
#include <algorithm>
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "arma_fit.hpp"
#include "perturbed_starts.hpp"
#include "task_graph.hpp"

namespace model_identifier {
namespace {

struct Start {
  std::vector<double> ar, ma;
  const char* label;
};

// (ar, ma) padded with zeros to orders (p, q): a start of a candidate that
// nests theirs, at the same likelihood.
Start padded(const ArmaFit& from, int p, int q, const char* label) {
  Start s{from.ar, from.ma, label};
  s.ar.resize(static_cast<std::size_t>(p), 0.0);
  s.ma.resize(static_cast<std::size_t>(q), 0.0);
  return s;
}

std::vector<double> key(const Start& s) {
  std::vector<double> k = s.ar;
  k.insert(k.end(), s.ma.begin(), s.ma.end());
  return k;
}

// The fits of the grid as the nodes of a task graph, in stages: a stage
// of a candidate is a list of starts (at most kSlots, each searched on a
// node of its own, so that one candidate's searches run at once on both
// cores instead of one after the other), then a node that takes their
// ends in the list's order; or a job, one node. The list is computed,
// from what the stage waits for, by each node that needs it.
class StagedSearches {
 public:
  static constexpr std::size_t kSlots = 4;  // the most starts a stage lists (restarts)
  using Starts = std::function<std::vector<Start>(std::size_t candidate)>;
  using Taken = std::function<void(std::size_t candidate)>;
  using Job = std::function<void(std::size_t candidate)>;

  StagedSearches(std::span<const double> y, std::vector<ArmaFit>& fits, const StopCheck& stop)
      : y_(y), fits_(fits), stop_(stop), searched_(fits.size()) {}

  // A stage for every candidate; `taken` runs after its ends are taken.
  // Returns the stage's index.
  std::size_t add_stage(Starts starts, Taken taken = {}) {
    stages_.push_back({std::move(starts),
                       std::move(taken),
                       {},
                       std::vector<std::array<ArmaSearch, kSlots>>(fits_.size())});
    return stages_.size() - 1;
  }
  // A stage that is one job per candidate.
  std::size_t add_job(Job job) {
    stages_.push_back({{}, {}, std::move(job), {}});
    return stages_.size() - 1;
  }

  // Nodes: per stage and candidate, kSlots searches, then the take.
  std::size_t node_count() const { return stages_.size() * fits_.size() * (kSlots + 1); }
  std::size_t search_node(std::size_t stage, std::size_t i, std::size_t slot) const {
    return (stage * fits_.size() + i) * (kSlots + 1) + slot;
  }
  std::size_t take_node(std::size_t stage, std::size_t i) const {
    return search_node(stage, i, kSlots);
  }

  // The graph: stage `stage` of candidate i waits for the take nodes
  // `waits_for(stage, i)`; its take waits for its searches.
  void run(const std::function<std::vector<std::size_t>(std::size_t, std::size_t)>& waits_for,
           const std::vector<int>& candidate_priority) {
    std::vector<std::vector<std::size_t>> after(node_count());
    std::vector<int> priority(node_count());
    for (std::size_t stage = 0; stage < stages_.size(); ++stage) {
      for (std::size_t i = 0; i < fits_.size(); ++i) {
        const std::vector<std::size_t> before = waits_for(stage, i);
        for (std::size_t slot = 0; slot < kSlots; ++slot) {
          after[search_node(stage, i, slot)] = before;
          after[take_node(stage, i)].push_back(search_node(stage, i, slot));
        }
        for (std::size_t slot = 0; slot <= kSlots; ++slot)
          priority[search_node(stage, i, slot)] = candidate_priority[i];
      }
    }
    run_task_graph(after, priority, [&](std::size_t node) {
      const std::size_t slot = node % (kSlots + 1);
      const std::size_t stage = node / (kSlots + 1) / fits_.size();
      const std::size_t i = node / (kSlots + 1) % fits_.size();
      if (slot < kSlots) {
        search(stage, i, slot);
      } else {
        take(stage, i);
      }
    });
  }

 private:
  struct Stage {
    Starts starts;
    Taken taken;
    Job job;
    std::vector<std::array<ArmaSearch, kSlots>> ends;
  };

  // Whether start k of the list is one candidate i was not searched from
  // before (a search is deterministic: from a start already tried it would
  // end where that one did).
  bool is_new(std::size_t i, const std::vector<Start>& starts, std::size_t k) const {
    const std::vector<double> mine = key(starts[k]);
    if (std::find(searched_[i].begin(), searched_[i].end(), mine) != searched_[i].end())
      return false;
    for (std::size_t j = 0; j < k; ++j)
      if (key(starts[j]) == mine) return false;
    return true;
  }

  void search(std::size_t stage, std::size_t i, std::size_t slot) {
    if (stages_[stage].job) {
      if (slot == 0) stages_[stage].job(i);
      return;
    }
    const std::vector<Start> starts = stages_[stage].starts(i);
    if (slot >= starts.size() || !is_new(i, starts, slot)) return;
    stages_[stage].ends[i][slot] =
        search_arma(y_, fits_[i], starts[slot].ar, starts[slot].ma, stop_);
  }

  void take(std::size_t stage, std::size_t i) {
    Stage& s = stages_[stage];
    if (s.job) return;
    const std::vector<Start> starts = s.starts(i);
    std::vector<bool> fresh(starts.size());
    for (std::size_t k = 0; k < starts.size(); ++k) fresh[k] = is_new(i, starts, k);
    for (std::size_t k = 0; k < starts.size(); ++k) {
      if (!fresh[k]) continue;
      searched_[i].push_back(key(starts[k]));
      // A list longer than the slots: the rest is searched here.
      ArmaSearch end = k < kSlots ? std::move(s.ends[i][k])
                                  : search_arma(y_, fits_[i], starts[k].ar, starts[k].ma, stop_);
      take_search(fits_[i], std::move(end), starts[k].label);
    }
    s.ends[i] = {};
    if (s.taken) s.taken(i);
  }

  std::span<const double> y_;
  std::vector<ArmaFit>& fits_;
  const StopCheck& stop_;
  // The starts each candidate was searched from.
  std::vector<std::vector<std::vector<double>>> searched_;
  std::vector<Stage> stages_;
};

}  // namespace

std::vector<ArmaFit> fit_arma_grid(std::span<const double> y, int max_p, int max_q,
                                   std::span<const bool> trends, bool restarts,
                                   const StopCheck& stop) {
  const std::size_t per_trend = static_cast<std::size_t>((max_p + 1) * (max_q + 1));
  auto slot = [&](std::size_t trend_index, int p, int q) {
    return trend_index * per_trend + static_cast<std::size_t>(p * (max_q + 1) + q);
  };
  struct Task {
    std::size_t trend_index;
    int p, q;
  };
  std::vector<Task> tasks;
  for (std::size_t t = 0; t < trends.size(); ++t)
    for (int p = 0; p <= max_p; ++p)
      for (int q = 0; q <= max_q; ++q) tasks.push_back({t, p, q});
  const std::size_t m = tasks.size();
  std::vector<ArmaFit> fits(m);

  const bool other = trends.size() > 1;
  auto other_trend = [&](std::size_t i) {
    return slot(1 - tasks[i].trend_index, tasks[i].p, tasks[i].q);
  };
  // The nested neighbours (p-1, q) and (p, q-1) of candidate i.
  std::vector<std::vector<std::size_t>> neighbours(m);
  std::vector<int> priority(m);
  for (std::size_t i = 0; i < m; ++i) {
    const Task& t = tasks[i];
    priority[i] = t.p + t.q;
    if (t.p > 0) neighbours[i].push_back(slot(t.trend_index, t.p - 1, t.q));
    if (t.q > 0) neighbours[i].push_back(slot(t.trend_index, t.p, t.q - 1));
  }
  StagedSearches searches(y, fits, stop);

  // Each candidate's search from statsmodels' start. No cold start from
  // zeros: the warm start from ARMA(0,0) is that start for p + q = 1, and
  // the neighbours' optima are better ones below. Each result has its own
  // slot, so the output does not depend on the number of workers.
  std::vector<ArmaFit> cold(m);
  const std::size_t first = searches.add_job([&](std::size_t i) {
    const Task& t = tasks[i];
    fits[i] = fit_arma(y, t.p, t.q, trends[t.trend_index], /*from_zeros=*/false, stop);
    cold[i] = fits[i];
  });

  // Warm starts: a candidate that nests a neighbour ((p-1, q) with
  // phi_p = 0, (p, q-1) with theta_q = 0) can always reach the neighbour's
  // likelihood, and from there often a higher maximum than from the cold
  // starts (statsmodels' own best fits of the fixture set come from such
  // starts); the same (phi, theta) is a start for the other trend. Each
  // candidate starts from its neighbours' final optima (as their own warm
  // starts left them), from the other trend's as its cold fit left it (the
  // two trends of one order are searched at the same time) and, in a
  // stage of its own, from the other trend's as its warm starts left it.
  std::vector<ArmaFit> warmed(m);
  const std::size_t warm = searches.add_stage(
      [&](std::size_t i) {
        const Task& t = tasks[i];
        std::vector<Start> starts;
        if (t.p + t.q == 0) return starts;
        if (t.p > 0) {
          starts.push_back(
              padded(warmed[slot(t.trend_index, t.p - 1, t.q)], t.p, t.q, "warm from ARMA(p-1,q)"));
        }
        if (t.q > 0) {
          starts.push_back(
              padded(warmed[slot(t.trend_index, t.p, t.q - 1)], t.p, t.q, "warm from ARMA(p,q-1)"));
        }
        if (other) {
          const ArmaFit& from = cold[other_trend(i)];
          starts.push_back({from.ar, from.ma, "warm from the other trend"});
        }
        return starts;
      },
      [&](std::size_t i) { warmed[i] = fits[i]; });
  // The grid's optimum of each candidate, before any restart.
  std::vector<double> settled(m);
  const std::size_t once_more = searches.add_stage(
      [&](std::size_t i) {
        std::vector<Start> starts;
        if (!other || tasks[i].p + tasks[i].q == 0) return starts;
        const ArmaFit& from = warmed[other_trend(i)];
        starts.push_back({from.ar, from.ma, "warm from the other trend"});
        return starts;
      },
      [&](std::size_t i) { settled[i] = fits[i].llf; });

  // Restarts where an optimum has a shape known to hide another maximum
  // nearby (perturbed_starts.hpp: nearly cancelling roots, a root near the
  // unit circle), and what they gain carried on: a candidate whose nested
  // neighbour ((p-1, q), (p, q-1), and for trend c the same order without
  // a mean) moved searches from the neighbour's new optimum first. They
  // read no other candidate's grid optimum, and no grid search reads what
  // they find (the warm starts read the copies above), so each candidate's
  // restarts start once its own grid searches are over, beside the grid's
  // searches of the larger orders: every search is the same with or
  // without the restarts, and an optimum only ever rises.
  // Not at the unit circle itself: a supremum on the edge is approached,
  // not a maximum another start could better.
  std::vector<char> moved(m, 0);
  std::vector<std::vector<std::size_t>> nested = neighbours;
  for (std::size_t i = 0; i < m; ++i) {
    const Task& t = tasks[i];
    if (other && trends[t.trend_index] && !trends[1 - t.trend_index])
      nested[i].push_back(other_trend(i));
  }
  constexpr std::size_t kNoStage = ~std::size_t{0};
  std::size_t carry = kNoStage, restart = kNoStage;
  if (restarts) {
    carry = searches.add_stage([&](std::size_t i) {
      const Task& t = tasks[i];
      std::vector<Start> starts;
      if (t.p + t.q == 0) return starts;
      for (std::size_t from : nested[i]) {
        if (moved[from])
          starts.push_back(padded(fits[from], t.p, t.q, "warm from a nested candidate's restart"));
      }
      return starts;
    });
    restart = searches.add_stage(
        [&](std::size_t i) {
          std::vector<Start> starts;
          if (tasks[i].p + tasks[i].q == 0 || fits[i].at_unit_circle) return starts;
          for (ArmaStart& s : perturbed_starts(fits[i].ar, fits[i].ma))
            starts.push_back({std::move(s.ar), std::move(s.ma), s.label});
          return starts;
        },
        [&](std::size_t i) { moved[i] = fits[i].llf > settled[i]; });
  }
  // The verdict on each final optimum (the exact gradient), once no search
  // reads it any more: after the candidate's last stage, and after the
  // carried restarts of the candidates that nest it.
  const std::size_t verdict =
      searches.add_job([&](std::size_t i) { take_exact_verdict(y, fits[i]); });
  std::vector<std::vector<std::size_t>> nesting(m);
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t from : nested[i]) nesting[from].push_back(i);

  // Each stage as soon as what it reads is final: the same starts as waves
  // of p + q would make, without a wave's last candidate leaving a core
  // idle.
  searches.run(
      [&](std::size_t stage, std::size_t i) {
        std::vector<std::size_t> before;
        if (stage == warm) {
          before = {searches.take_node(first, i)};
          if (other) before.push_back(searches.take_node(first, other_trend(i)));
          for (std::size_t from : neighbours[i]) before.push_back(searches.take_node(warm, from));
        } else if (stage == once_more) {
          before = {searches.take_node(warm, i)};
          if (other) before.push_back(searches.take_node(warm, other_trend(i)));
        } else if (stage == carry) {
          before = {searches.take_node(once_more, i)};
          for (std::size_t from : nested[i]) before.push_back(searches.take_node(restart, from));
        } else if (stage == restart) {
          before = {searches.take_node(carry, i)};
        } else if (stage == verdict) {
          if (!restarts) return std::vector<std::size_t>{searches.take_node(once_more, i)};
          before = {searches.take_node(restart, i)};
          for (std::size_t by : nesting[i]) before.push_back(searches.take_node(carry, by));
        }
        return before;
      },
      priority);
  return fits;
}

}  // namespace model_identifier
