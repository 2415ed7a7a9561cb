#include "replay/forge_replay/report_svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <numbers>

namespace forgetwin::replay {
namespace {

struct Point {
  double x = 0, y = 0;
};
using Series = std::vector<Point>;

struct Curves {
  Series load_measured, load_predicted;      // (stroke mm, load kN)
  Series stress_measured, stress_predicted;  // (true strain, true stress MPa)
  Series load_band_high, load_band_low;      // the predicted load's 1-sigma band (stroke mm, kN)
  Series stress_band_high, stress_band_low;  // the same on the stress (true strain, MPa)
  // The estimator's (rows with estimates, first stroke, pressing): against stroke mm.
  Series load_corrected;                         // kN
  Series mu, mu_high, mu_low;                    // mean and 1-sigma band, 1
  Series dT, dT_high, dT_low;                    // K
  Series forecast, forecast_high, forecast_low;  // kN at the forecast stroke
};

// A panel's place on the page (px) and its data ranges.
struct Panel {
  double left = 0, top = 0, width = 0, height = 0;  // plot area, px
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;            // data range shown
  double x_step = 1, y_step = 1;                    // tick spacing, data units
  double X(double x) const { return left + (x - x0) / (x1 - x0) * width; }
  double Y(double y) const { return top + height - (y - y0) / (y1 - y0) * height; }
};

constexpr double kPageWidth = 1100, kPageHeight = 520;  // px
constexpr double kEstimateRowHeight = 430;              // px added below with estimates
constexpr const char* kMeasuredColour = "#1f5fbf";
constexpr const char* kPredictedColour = "#d2461e";
constexpr const char* kEstimateColour = "#2a8a3a";

[[gnu::format(printf, 2, 3)]] void Printf(std::string& out, const char* format, ...) {
  char text[512];
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(text, sizeof text, format, args);
  va_end(args);
  out.append(text, static_cast<std::size_t>(std::clamp(n, 0, int{sizeof text} - 1)));
}

std::string Escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// The index of the deepest accepted ram position: the end of the loading part.
std::size_t DeepestRow(const std::vector<ReplayRow>& rows) {
  std::size_t deepest = 0;
  double deepest_m = -INFINITY;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (HasPrediction(rows[i].status) && rows[i].ram_position_m > deepest_m) {
      deepest_m = rows[i].ram_position_m;
      deepest = i;
    }
  }
  return deepest;
}

// Eq. (2): true stress of load F at stroke s, MPa.
double TrueStress_MPa(double load_N, double stroke_m, double area0_m2, double height0_m) {
  return load_N * (height0_m - stroke_m) / (area0_m2 * height0_m) * 1e-6;
}

Curves CurvesOf(const std::vector<ReplayRow>& rows, const ReportInfo& info) {
  Curves c;
  const double area0_m2 = std::numbers::pi * info.billet_radius_m * info.billet_radius_m;
  const double h0 = info.billet_height_m;
  const std::size_t end = rows.empty() ? 0 : DeepestRow(rows) + 1;
  for (std::size_t i = 0; i < end; ++i) {
    const ReplayRow& r = rows[i];
    const double s = r.ram_position_m;
    if (!HasPrediction(r.status) || !(s >= 0.0) || !(s < h0)) continue;
    const double strain = std::log(h0 / (h0 - s));
    if (std::isfinite(r.measured_load_N)) {
      c.load_measured.push_back({s * 1e3, r.measured_load_N * 1e-3});
      c.stress_measured.push_back({strain, TrueStress_MPa(r.measured_load_N, s, area0_m2, h0)});
    }
    if (std::isfinite(r.predicted_load_N)) {
      const double stress = TrueStress_MPa(r.predicted_load_N, s, area0_m2, h0);
      c.load_predicted.push_back({s * 1e3, r.predicted_load_N * 1e-3});
      c.stress_predicted.push_back({strain, stress});
      const double u = info.band ? BandRelativeSigma(*info.band, r) : NAN;
      if (std::isfinite(u)) {
        c.load_band_high.push_back({s * 1e3, r.predicted_load_N * 1e-3 * (1.0 + u)});
        c.load_band_low.push_back({s * 1e3, r.predicted_load_N * 1e-3 * (1.0 - u)});
        c.stress_band_high.push_back({strain, stress * (1.0 + u)});
        c.stress_band_low.push_back({strain, stress * (1.0 - u)});
      }
    }
    if (r.has_estimate && std::isfinite(r.forecast_load_N) && r.stroke == rows[end - 1].stroke) {
      const double x = s * 1e3;
      c.load_corrected.push_back({x, r.corrected_load_N * 1e-3});
      c.mu.push_back({x, r.friction});
      c.mu_high.push_back({x, r.friction + r.friction_sigma});
      c.mu_low.push_back({x, r.friction - r.friction_sigma});
      c.dT.push_back({x, r.temperature_offset_K});
      c.dT_high.push_back({x, r.temperature_offset_K + r.temperature_offset_sigma_K});
      c.dT_low.push_back({x, r.temperature_offset_K - r.temperature_offset_sigma_K});
      c.forecast.push_back({x, r.forecast_load_N * 1e-3});
      c.forecast_high.push_back({x, (r.forecast_load_N + r.forecast_sigma_N) * 1e-3});
      c.forecast_low.push_back({x, (r.forecast_load_N - r.forecast_sigma_N) * 1e-3});
    }
  }
  return c;
}

// A tick spacing of 1, 2 or 5 x 10^k giving about 5 to 10 ticks over `span`.
double NiceStep(double span) {
  if (!(span > 0.0)) return 1.0;
  const double raw = span / 6.0;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / decade;
  return (m < 1.5 ? 1.0 : m < 3.5 ? 2.0 : m < 7.5 ? 5.0 : 10.0) * decade;
}

// Data range from 0 (or the data's minimum) to the data's maximum, rounded out to whole ticks.
void Fit(const std::vector<const Series*>& series, Panel& p) {
  double x_lo = 0, x_hi = 0, y_lo = 0, y_hi = 0;
  for (const Series* s : series) {
    for (const Point& q : *s) {
      x_lo = std::min(x_lo, q.x);
      x_hi = std::max(x_hi, q.x);
      y_lo = std::min(y_lo, q.y);
      y_hi = std::max(y_hi, q.y);
    }
  }
  if (!(x_hi > x_lo)) x_hi = x_lo + 1.0;
  if (!(y_hi > y_lo)) y_hi = y_lo + 1.0;
  p.x_step = NiceStep(x_hi - x_lo);
  p.y_step = NiceStep(y_hi - y_lo);
  p.x0 = std::floor(x_lo / p.x_step) * p.x_step;
  p.x1 = std::ceil(x_hi / p.x_step) * p.x_step;
  p.y0 = std::floor(y_lo / p.y_step) * p.y_step;
  p.y1 = std::ceil(y_hi / p.y_step) * p.y_step;
}

void DrawAxes(std::string& out, const Panel& p, const char* x_label, const char* y_label) {
  Printf(out,
         "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" "
         "stroke=\"#333\"/>\n",
         p.left, p.top, p.width, p.height);
  const int nx = static_cast<int>(std::lround((p.x1 - p.x0) / p.x_step));
  for (int i = 0; i <= nx; ++i) {
    const double v = p.x0 + i * p.x_step;
    const double x = p.X(v);
    Printf(out, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>\n", x,
           p.top, x, p.top + p.height);
    Printf(out, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%g</text>\n", x,
           p.top + p.height + 16, v);
  }
  const int ny = static_cast<int>(std::lround((p.y1 - p.y0) / p.y_step));
  for (int i = 0; i <= ny; ++i) {
    const double v = p.y0 + i * p.y_step;
    const double y = p.Y(v);
    Printf(out, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>\n", p.left,
           y, p.left + p.width, y);
    Printf(out, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%g</text>\n", p.left - 6, y + 4,
           v);
  }
  Printf(out, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%s</text>\n",
         p.left + p.width / 2, p.top + p.height + 40, x_label);
  Printf(out,
         "<text transform=\"translate(%.1f,%.1f) rotate(-90)\" text-anchor=\"middle\">%s"
         "</text>\n",
         p.left - 50, p.top + p.height / 2, y_label);
}

void DrawSeries(std::string& out, const Panel& p, const Series& s, const char* colour,
                const char* dash) {
  if (s.empty()) return;
  Printf(out,
         "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"2\" stroke-dasharray=\"%s\" "
         "points=\"",
         colour, dash);
  for (const Point& q : s)
    Printf(out, "%.2f,%.2f ", p.X(q.x), p.Y(q.y));
  out += "\"/>\n";
}

// The band between `high` and `low` (same x), filled: high left to right, low back.
void DrawBand(std::string& out, const Panel& p, const Series& high, const Series& low,
              const char* colour = kPredictedColour) {
  if (high.empty()) return;
  Printf(out, "<polygon fill=\"%s\" fill-opacity=\"0.18\" stroke=\"none\" points=\"", colour);
  for (const Point& q : high)
    Printf(out, "%.2f,%.2f ", p.X(q.x), p.Y(q.y));
  for (auto q = low.rbegin(); q != low.rend(); ++q)
    Printf(out, "%.2f,%.2f ", p.X(q->x), p.Y(q->y));
  out += "\"/>\n";
}

// One legend line: a stroke `dash` in `colour` (or a filled box when `box`) and its text.
void LegendEntry(std::string& out, double x, double y, const char* colour, const char* dash,
                 bool box, const char* text) {
  if (box) {
    Printf(out,
           "<rect x=\"%.1f\" y=\"%.1f\" width=\"30\" height=\"10\" fill=\"%s\" "
           "fill-opacity=\"0.18\"/>\n",
           x, y - 5, colour);
  } else {
    Printf(out,
           "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" "
           "stroke-width=\"2\" stroke-dasharray=\"%s\"/>\n",
           x, y, x + 30, y, colour, dash);
  }
  Printf(out, "<text x=\"%.1f\" y=\"%.1f\">%s</text>\n", x + 38, y + 4, text);
}

// Top left; with the estimator's entries, bottom right (the forecast runs along the top).
void DrawLegend(std::string& out, const Panel& p, bool band, bool estimates) {
  const int lines = 2 + (band ? 1 : 0) + (estimates ? 2 : 0);
  const double width = band || estimates ? 268 : 150, height = 22.0 * lines + 2;
  const double x = estimates ? p.left + p.width - width - 4 : p.left + 14;
  const double y = estimates ? p.top + p.height - height - 4 + 12 : p.top + 18;
  Printf(out,
         "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.0f\" height=\"%.0f\" fill=\"white\" "
         "stroke=\"#999\"/>\n",
         x - 6, y - 12, width, height);
  double row = y;
  LegendEntry(out, x, row, kMeasuredColour, "none", false, "measured");
  LegendEntry(out, x, row += 22, kPredictedColour, "6 3", false, "predicted (twin)");
  if (band) {
    LegendEntry(out, x, row += 22, kPredictedColour, "", true,
                "1-sigma flow-stress band (cross-validation)");
  }
  if (!estimates) return;
  LegendEntry(out, x, row += 22, kEstimateColour, "2 2", false, "estimator's load");
  LegendEntry(out, x, row += 22, kEstimateColour, "8 3 2 3", false,
              "forecast end load, 1 sigma band");
}

void DrawPanel(std::string& out, Panel p, const Series& measured, const Series& predicted,
               const Series& band_high, const Series& band_low, const char* title,
               const char* x_label, const char* y_label, const Series* forecast_high = nullptr) {
  const bool estimates = forecast_high != nullptr && !forecast_high->empty();
  static const Series kNone;
  Fit({&measured, &predicted, &band_high, &band_low, estimates ? forecast_high : &kNone}, p);
  Printf(out,
         "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" font-weight=\"bold\">%s"
         "</text>\n",
         p.left + p.width / 2, p.top - 10, title);
  DrawAxes(out, p, x_label, y_label);
  DrawBand(out, p, band_high, band_low);
  DrawSeries(out, p, measured, kMeasuredColour, "none");
  DrawSeries(out, p, predicted, kPredictedColour, "6 3");
  DrawLegend(out, p, !band_high.empty(), estimates);
}

// One estimate against stroke with its 1-sigma band, in the estimator's colour; `note` under
// the title.
void DrawEstimatePanel(std::string& out, Panel p, const Series& mean, const Series& high,
                       const Series& low, const char* title, const char* y_label,
                       const std::string& note) {
  Fit({&mean, &high, &low}, p);
  Printf(out,
         "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" font-weight=\"bold\">%s"
         "</text>\n",
         p.left + p.width / 2, p.top - 24, title);
  Printf(out, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%s</text>\n",
         p.left + p.width / 2, p.top - 8, Escape(note).c_str());
  DrawAxes(out, p, "stroke (ram position) [mm]", y_label);
  DrawBand(out, p, high, low, kEstimateColour);
  DrawSeries(out, p, mean, kEstimateColour, "none");
}

// The corrected load on the load panel, and the estimates' row below.
void DrawEstimates(std::string& out, const Curves& c, const Accuracy& accuracy) {
  const StrokeEstimate* e = accuracy.estimates.empty() ? nullptr : &accuracy.estimates.front();
  char mu_note[160], dT_note[160];
  std::snprintf(mu_note, sizeof mu_note,
                "mean and 1 sigma; at 30 %% height reduction %.3f +- %.3f, at the end %.3f +- %.3f",
                e ? e->mu_at_30 : NAN, e ? e->mu_sigma_at_30 : NAN, e ? e->mu_at_end : NAN,
                e ? e->mu_sigma_at_end : NAN);
  std::snprintf(
      dT_note, sizeof dT_note,
      "billet minus its thermocouple; at 30 %% %+.1f +- %.1f K, at the end %+.1f +- %.1f K",
      e ? e->dT_at_30_K : NAN, e ? e->dT_sigma_at_30_K : NAN, e ? e->dT_at_end_K : NAN,
      e ? e->dT_sigma_at_end_K : NAN);
  DrawEstimatePanel(out, Panel{.left = 90, .top = 560, .width = 420, .height = 300}, c.mu,
                    c.mu_high, c.mu_low, "Estimated friction coefficient mu", "mu [-]", mu_note);
  DrawEstimatePanel(out, Panel{.left = 640, .top = 560, .width = 420, .height = 300}, c.dT,
                    c.dT_high, c.dT_low, "Estimated billet temperature offset dT", "dT [K]",
                    dT_note);
}

std::string Percent(double fraction) {
  char text[32];
  if (!std::isfinite(fraction)) return "n/a";
  std::snprintf(text, sizeof text, "%+.1f %%", fraction * 100.0);
  return text;
}

}  // namespace

std::string ReportSvg(const std::vector<ReplayRow>& rows, const Accuracy& accuracy,
                      const ReportInfo& info) {
  const Curves c = CurvesOf(rows, info);
  const bool estimates = !c.mu.empty();
  const double page_height = kPageHeight + (estimates ? kEstimateRowHeight : 0.0);
  std::string out;
  Printf(out,
         "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
         "version=\"1.1\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" "
         "font-family=\"sans-serif\" font-size=\"12\">\n",
         kPageWidth, page_height, kPageWidth, page_height);
  out += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  std::string title =
      "forge-replay: case " + Escape(info.case_name) + " on log " + Escape(info.log_name);
  Printf(out,
         "<text x=\"%.1f\" y=\"24\" text-anchor=\"middle\" font-size=\"16\" "
         "font-weight=\"bold\">%s</text>\n",
         kPageWidth / 2, title.c_str());
  const std::string mean_abs = std::isfinite(accuracy.mean_abs_rel_error)
                                   ? Percent(accuracy.mean_abs_rel_error).substr(1)
                                   : "n/a";
  std::string in_band;
  if (std::isfinite(accuracy.band_coverage)) {
    char text[96];
    std::snprintf(text, sizeof text, "; %.0f %% of them within the 1-sigma band (mean %.1f %%)",
                  accuracy.band_coverage * 100.0, accuracy.mean_band_relative_sigma * 100.0);
    in_band = text;
  }
  Printf(out,
         "<text x=\"%.1f\" y=\"44\" text-anchor=\"middle\" font-size=\"14\">mean |load "
         "error| %s, mean signed error %s, over %lld samples of the compression window%s"
         "</text>\n",
         kPageWidth / 2, mean_abs.c_str(), Percent(accuracy.mean_signed_rel_error).c_str(),
         static_cast<long long>(accuracy.samples_used), in_band.c_str());
  const Panel load_panel{.left = 90, .top = 90, .width = 420, .height = 340};
  DrawPanel(out, load_panel, c.load_measured, c.load_predicted, c.load_band_high, c.load_band_low,
            "Press load against stroke", "stroke (ram position) [mm]", "load [kN]",
            &c.forecast_high);
  if (estimates) {
    // The same scales as DrawPanel fitted: the corrected load and the forecast with its band.
    Panel p = load_panel;
    Fit({&c.load_measured, &c.load_predicted, &c.load_band_high, &c.load_band_low,
         &c.forecast_high},
        p);
    DrawBand(out, p, c.forecast_high, c.forecast_low, kEstimateColour);
    DrawSeries(out, p, c.load_corrected, kEstimateColour, "2 2");
    DrawSeries(out, p, c.forecast, kEstimateColour, "8 3 2 3");
    DrawEstimates(out, c, accuracy);
  }
  DrawPanel(out, Panel{.left = 640, .top = 90, .width = 420, .height = 340}, c.stress_measured,
            c.stress_predicted, c.stress_band_high, c.stress_band_low,
            "True stress against true strain (uniform deformation)", "true strain ln(H0/H) [-]",
            "true stress F H / (A0 H0) [MPa]");
  out += "</svg>\n";
  return out;
}

}  // namespace forgetwin::replay
