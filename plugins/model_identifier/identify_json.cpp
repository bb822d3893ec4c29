#include "identify_json.hpp"

#include <string>

namespace model_identifier {

nlohmann::json to_json(const Identification& id) {
  using nlohmann::json;
  json out;
  out["n"] = id.n;
  out["mean"] = id.mean;
  out["centered"] = id.centered;
  json adf = json::array();
  for (const AdfResult& a : id.adf) {
    adf.push_back(
        {{"regression", std::string(to_string(a.regression))},
         {"statistic", a.statistic},
         {"pvalue", a.pvalue},
         {"usedlag", a.usedlag},
         {"maxlag", a.maxlag},
         {"nobs", a.nobs},
         {"critical", {{"1%", a.critical[0]}, {"5%", a.critical[1]}, {"10%", a.critical[2]}}}});
  }
  out["adf"] = adf;
  out["acf"] = id.acf;
  out["pacf"] = id.pacf;
  out["band"] = id.band;
  json candidates = json::array();
  for (const ArmaFit& f : id.candidates) {
    candidates.push_back({{"p", f.p},
                          {"q", f.q},
                          {"trend", std::string(f.trend())},
                          {"llf", f.llf},
                          {"aic", f.aic},
                          {"bic", f.bic},
                          {"params", f.params()},
                          {"converged", f.converged},
                          {"at_unit_circle", f.at_unit_circle},
                          {"gradient_norm", f.gradient_norm},
                          {"starts_tried", f.starts_tried},
                          {"start_won", f.start_won}});
  }
  out["candidates"] = candidates;
  const ArmaFit& best = id.candidates.at(id.best);
  out["best"] = {{"p", best.p},     {"q", best.q},           {"trend", std::string(best.trend())},
                 {"aic", best.aic}, {"bic", best.bic},       {"ar", best.ar},
                 {"ma", best.ma},   {"constant", best.mean}, {"sigma2", best.sigma2}};
  out["ar1_ls"] = id.ar1_ls;
  // Only when a candidate was passed over, so that the file of an
  // ordinary identification keeps its keys.
  if (!id.notes.empty()) out["notes"] = id.notes;
  out["ljung_box"] = {{"lags", id.ljung_box.lags},
                      {"df", id.ljung_box.df},
                      {"statistic", id.ljung_box.statistic},
                      {"pvalue", id.ljung_box.pvalue}};
  out["noise_split"] = {{"source", id.noise.source},
                        {"phi", id.noise.phi},
                        {"process_variance", id.noise.process_variance},
                        {"measurement_variance", id.noise.measurement_variance},
                        {"identifiable", id.noise.identifiable}};
  if (id.noise.source == "ar_noise_ml") {
    auto& split = out["noise_split"];
    split["method"] =
        "exact likelihood of AR(p) + white measurement noise, stationary initialization "
        "(statsmodels SARIMAX(order=(p, 0, 0), measurement_error=True)), on the centered window";
    split["state_ar"] = id.noise.state_ar;
    split["llf"] = id.noise.llf;
    if (!id.noise.std_errors.empty()) {
      const auto p = id.noise.state_ar.size();
      split["std_errors"] = {
          {"state_ar", std::vector<double>(id.noise.std_errors.begin(),
                                           id.noise.std_errors.begin() + static_cast<long>(p))},
          {"process_variance", id.noise.std_errors[p]},
          {"measurement_variance", id.noise.std_errors[p + 1]}};
    } else {
      split["std_errors"] = nullptr;
    }
  }
  if (!id.noise.note.empty()) out["noise_split"]["note"] = id.noise.note;
  return out;
}

}  // namespace model_identifier
