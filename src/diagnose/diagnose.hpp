#pragma once
// The diagnosis stage: what the LSDOF model of the identification
// stage misses in a drop record, which physical effect of a catalogue explains
// it, the extended model with that effect, and the gain in held-out error.
//
// Every model here, the baseline included, is compared with the record the
// way timefit is (docs/identification.md): the model's raw acceleration over
// the segment from up to 0.1 s before impact to the end of the window passes
// through the same zero-phase Butterworth as the record. The window is cut
// into blocks of block_s; even blocks are fitted, odd blocks are held out
// (docs/diagnosis.md says why interleaved blocks and not a tail).
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ident/identify.hpp"
#include "ident/record.hpp"

namespace pfw::diagnose {

// The catalogue's candidate names, in the order they are reported
// (src/diagnose/catalogue.cpp).
const std::vector<std::string>& candidate_names();
bool is_candidate(const std::string& name);
// The names fit_model takes, for messages: "lsdof, rotation_locked, ... or second_mode".
std::string model_names_text();

struct DiagnoseOptions {
  ident::IdentOptions ident;  // window, filter, mass: as `pfwheel identify`
  double block_s = 0.1;       // fit / held-out blocks (5 periods of the 28 Hz filter's response)
  int max_order = 6;          // highest rotation order tried (and k f_rot <= max_line_hz)
  double max_line_hz = 25.0;  // the PIA filter keeps < 25 Hz
  int ljung_box_lags = 10;
  // Thresholds (docs/diagnosis.md, "Calibration"): set on clean synthetic
  // records (tests/diagnose, `pfw_diagnose_sweep`) for a false-alarm rate <= 2 %.
  double alpha = 1e-4;            // p-value of a candidate's likelihood-ratio statistic
  double min_gain = 0.03;         // held-out gain a candidate must reach to count as significant
  double white_alpha = 1e-3;      // Ljung-Box p below this: residual not white
  // "Explains the residual": held-out rms at most explain_ratio x the noise
  // floor, or at most explain_rel x the baseline's held-out rms.
  double explain_ratio = 1.6;
  double explain_rel = 0.2;
  void validate() const;
};

using Params = std::vector<std::pair<std::string, double>>;

struct ResidualStats {
  double rms_mps2 = 0;          // filtered residual over the fitted blocks
  double heldout_rms_mps2 = 0;  // over the held-out blocks
  double ljung_box_q = 0, ljung_box_p = 1;
  int ljung_box_lags = 0;
  int decimation = 1;  // residual decimated to the filter's bandwidth before Ljung-Box
  double mean_mps2 = 0, skewness = 0;
  double peak_hz = 0, peak_fraction = 0;  // highest line of the residual spectrum, share of its power
};

struct ModelFit {
  std::string name;  // "lsdof" or a candidate
  bool applicable = true;
  std::string note;  // why not applicable, or the chosen order, ...
  Params parameters;
  int num_params = 0;
  double sse_fit = 0, sse_heldout = 0;
  int n_fit = 0, n_heldout = 0;
  double n_eff = 0;  // effective number of independent residuals in the fitted blocks
  double aicc = 0;
  ResidualStats residual;
  bool converged = false;
  // The effect's own physical condition holds (second_mode: two distinct,
  // decaying modes; contact_loss: flight at the record's free-fall level);
  // an implausible fit cannot be significant. note says why.
  bool plausible = true;
  int impact_shift = 0;  // samples the fit moved the impact from timefit's choice
  // Signature statistic: a physical reading of the effect (units in the name).
  std::string signature_name;
  double signature_value = 0;
  // A candidate with variants (rotation_locked: one per order, 1..): the
  // fitted-block and held-out SSE of each, for pooling.
  std::vector<double> variant_sse_fit, variant_sse_heldout;
};

struct CandidateVerdict {
  std::string name;
  bool applicable = true;
  double lr_statistic = 0;  // n_eff ln(SSE_lsdof / SSE_candidate) over the fitted blocks
  int extra_params = 0;
  double p_value = 1;
  double heldout_rms_mps2 = 0;
  double gain = 0;  // 1 - heldout rms (candidate) / heldout rms (lsdof)
  double delta_aicc = 0;
  bool significant = false;
  bool explains = false;
};

struct RecordDiagnosis {
  std::string file;
  ident::IdentResult ident;
  double noise_floor_mps2 = 0;  // filtered record's rms over the free fall's steady part
  ModelFit baseline;
  std::vector<ModelFit> candidates;  // candidate_names() order
};

struct Diagnosis {
  std::vector<RecordDiagnosis> records;
  bool pooled = false;
  std::string condition;  // "rpm=131 fill_pct=90" when pooled
  ResidualStats baseline_pooled;
  std::vector<CandidateVerdict> verdicts;  // candidate_names() order
  std::vector<std::string> significant_causes;  // significant and explaining, by increasing delta AICc
  std::string named_cause;  // first of those, "none" or "unexplained"
  double gain = 0;          // of the named cause (0 for none / unexplained)
  bool baseline_white = true;
};

// Fits the LSDOF baseline and every candidate to each record and decides.
// Several records must share rpm and fill_pct: they are pooled.
Diagnosis diagnose(const std::vector<ident::Record>& records, const DiagnoseOptions& opt);

// One extended model on its own (`pfwheel identify --model NAME`): fitted to
// the whole window (no held-out blocks). name: a candidate or "lsdof".
ModelFit fit_model(const ident::Record& record, const std::string& name, const DiagnoseOptions& opt);

}  // namespace pfw::diagnose
