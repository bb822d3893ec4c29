// fit_arma_grid (arma_fit.hpp): which searches each candidate of the grid
// gets, and in what order.
#include <algorithm>
#include <string>
#include <vector>

#include "arma_fit.hpp"
#include "parallel_for.hpp"
#include "perturbed_starts.hpp"
#include "task_graph.hpp"

namespace model_identifier {
namespace {

// (ar, ma) padded with zeros to orders (p, q): a start of a candidate that
// nests theirs, at the same likelihood.
void pad(const ArmaFit& from, int p, int q, std::vector<double>& ar, std::vector<double>& ma) {
  ar = from.ar;
  ma = from.ma;
  ar.resize(static_cast<std::size_t>(p), 0.0);
  ma.resize(static_cast<std::size_t>(q), 0.0);
}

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
  std::vector<ArmaFit> fits(tasks.size());
  // The largest orders (the slowest fits) first, so that no worker is left
  // with one long fit at the end; each result has its own slot, so the
  // output does not depend on the number of workers.
  std::vector<std::size_t> order(tasks.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return tasks[a].p + tasks[a].q > tasks[b].p + tasks[b].q;
  });
  parallel_for(order.size(), [&](std::size_t i) {
    const Task& t = tasks[order[i]];
    // No cold start from zeros: the warm start from ARMA(0,0) is that start
    // for p + q = 1, and the neighbours' optima are better ones above.
    fits[order[i]] = fit_arma(y, t.p, t.q, trends[t.trend_index], /*from_zeros=*/false, stop);
  });

  // Warm starts: a candidate that nests a neighbour ((p-1, q) with
  // phi_p = 0, (p, q-1) with theta_q = 0) can always reach the neighbour's
  // likelihood, and from there often a higher maximum than from the cold
  // starts (statsmodels' own best fits of the fixture set come from such
  // starts); the same (phi, theta) is a start for the other trend. Each
  // candidate starts from its neighbours' final optima.
  const std::size_t other = trends.size() > 1 ? 1 : 0;
  // The starts each candidate was searched from: a search is deterministic,
  // so one from a start already tried (the other trend's optimum, when its
  // warm starts did not move it, mostly) would end where that one did.
  std::vector<std::vector<std::vector<double>>> searched(tasks.size());
  auto search_from = [&](std::size_t i, std::vector<double> ar, std::span<const double> ma,
                         const char* label) {
    std::vector<double> start = ar;
    start.insert(start.end(), ma.begin(), ma.end());
    if (std::find(searched[i].begin(), searched[i].end(), start) != searched[i].end()) return;
    searched[i].push_back(std::move(start));
    refine_arma(y, fits[i], ar, ma, label, false, stop);
  };
  // What each warm start reads: the neighbours' optima as their own warm
  // starts left them, the other trend's as its cold fit left it (the two
  // trends of one order are searched at the same time) and, for the last
  // start, as its warm starts left it.
  const std::vector<ArmaFit> cold = fits;
  std::vector<ArmaFit> warmed = fits;
  auto warm = [&](std::size_t i) {
    const Task& t = tasks[i];
    if (t.p > 0) {
      const ArmaFit& from = warmed[slot(t.trend_index, t.p - 1, t.q)];
      std::vector<double> ar = from.ar;
      ar.push_back(0.0);
      search_from(i, std::move(ar), from.ma, "warm from ARMA(p-1,q)");
    }
    if (t.q > 0) {
      const ArmaFit& from = warmed[slot(t.trend_index, t.p, t.q - 1)];
      std::vector<double> ma = from.ma;
      ma.push_back(0.0);
      search_from(i, from.ar, ma, "warm from ARMA(p,q-1)");
    }
    if (other) {
      const ArmaFit& from = cold[slot(1 - t.trend_index, t.p, t.q)];
      search_from(i, from.ar, from.ma, "warm from the other trend");
    }
    warmed[i] = fits[i];
  };
  auto once_more = [&](std::size_t i) {  // the other trend's final optimum
    const Task& t = tasks[i];
    const ArmaFit& from = warmed[slot(1 - t.trend_index, t.p, t.q)];
    search_from(i, from.ar, from.ma, "warm from the other trend");
  };
  // The candidates as a task graph (node i: the warm starts of candidate i;
  // node tasks.size() + i: its last start from the other trend), each
  // started as soon as what it reads is final: the same starts as waves of
  // p + q would make, without a wave's last candidate leaving a core idle.
  const std::size_t m = tasks.size();
  std::vector<std::vector<std::size_t>> after(2 * m);
  std::vector<int> priority(2 * m);
  std::vector<bool> skip(2 * m, false);
  for (std::size_t i = 0; i < m; ++i) {
    const Task& t = tasks[i];
    priority[i] = priority[m + i] = t.p + t.q;
    if (t.p + t.q == 0) {
      skip[i] = skip[m + i] = true;
      continue;
    }
    if (t.p > 0) after[i].push_back(slot(t.trend_index, t.p - 1, t.q));
    if (t.q > 0) after[i].push_back(slot(t.trend_index, t.p, t.q - 1));
    if (other) {
      after[m + i] = {i, slot(1 - t.trend_index, t.p, t.q)};
    } else {
      skip[m + i] = true;
    }
  }
  run_task_graph(after, priority, [&](std::size_t node) {
    if (skip[node]) return;
    if (node < m) {
      warm(node);
    } else {
      once_more(node - m);
    }
  });

  // Restarts where an optimum has a shape known to hide another maximum
  // nearby (perturbed_starts.hpp: nearly cancelling roots, a root near the
  // unit circle), and what they gain carried on: a candidate whose nested
  // neighbour ((p-1, q), (p, q-1), and for trend c the same order without
  // a mean) moved searches from the neighbour's new optimum first. A
  // second graph over the settled grid, so that every search above is the
  // same with or without the restarts, and an optimum only ever rises.
  // Not at the unit circle itself: a supremum on the edge is approached,
  // not a maximum another start could better.
  if (restarts) {
    std::vector<double> settled(m);
    for (std::size_t i = 0; i < m; ++i) settled[i] = fits[i].llf;
    std::vector<char> moved(m, 0);
    // The warm starts' neighbours, and for trend c the same order of trend n.
    std::vector<std::vector<std::size_t>> nested(after.begin(), after.begin() + m);
    for (std::size_t i = 0; i < m; ++i) {
      const Task& t = tasks[i];
      if (other && trends[t.trend_index] && !trends[1 - t.trend_index])
        nested[i].push_back(slot(1 - t.trend_index, t.p, t.q));
    }
    run_task_graph(nested, std::vector<int>(priority.begin(), priority.begin() + m),
                   [&](std::size_t i) {
                     const Task& t = tasks[i];
                     if (t.p + t.q == 0) return;
                     std::vector<double> ar, ma;
                     for (std::size_t from : nested[i]) {
                       if (!moved[from]) continue;
                       pad(fits[from], t.p, t.q, ar, ma);
                       search_from(i, ar, ma, "warm from a nested candidate's restart");
                     }
                     if (!fits[i].at_unit_circle) {
                       for (const ArmaStart& start : perturbed_starts(fits[i].ar, fits[i].ma))
                         search_from(i, start.ar, start.ma, start.label);
                     }
                     moved[i] = fits[i].llf > settled[i];
                   });
  }
  parallel_for(m, [&](std::size_t i) { take_exact_verdict(y, fits[i]); });
  return fits;
}

}  // namespace model_identifier
