#include "postproc/plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <vtkAxis.h>
#include <vtkCell.h>
#include <vtkCellType.h>
#include <vtkChartHistogram2D.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkColorTransferFunction.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDataArray.h>
#include <vtkDataSet.h>
#include <vtkDoubleArray.h>
#include <vtkImageData.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotLine.h>
#include <vtkPlotPoints.h>
#include <vtkPointData.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>
#include <vtkXMLGenericDataObjectReader.h>

#include "core/error.hpp"
#include "core/format.hpp"
#include "postproc/misfit.hpp"

namespace fs = std::filesystem;

namespace hpmseis::postproc {
namespace {

struct Rgb {
  unsigned char r, g, b;
};
// Distinct line colours (Okabe-Ito, readable by colour-blind viewers) after the black reference.
constexpr Rgb kPalette[] = {{0, 114, 178}, {213, 94, 0}, {0, 158, 115}, {204, 121, 167},
                            {230, 159, 0}, {86, 180, 233}, {120, 120, 120}};
Rgb palette(std::size_t k) { return kPalette[k % (sizeof(kPalette) / sizeof(kPalette[0]))]; }

vtkSmartPointer<vtkTable> xy_table(const std::vector<double>& x, const std::vector<double>& y,
                                   const std::string& x_name = "x", const std::string& y_name = "y") {
  auto table = vtkSmartPointer<vtkTable>::New();
  vtkNew<vtkDoubleArray> ax, ay;
  ax->SetName(x_name.c_str());
  ay->SetName(y_name.c_str());
  table->AddColumn(ax);
  table->AddColumn(ay);
  table->SetNumberOfRows(static_cast<vtkIdType>(x.size()));
  for (std::size_t k = 0; k < x.size(); ++k) {
    table->SetValue(static_cast<vtkIdType>(k), 0, x[k]);
    table->SetValue(static_cast<vtkIdType>(k), 1, y[k]);
  }
  return table;
}

vtkPlot* add_line(vtkChartXY* chart, const std::vector<double>& x, const std::vector<double>& y,
                  Rgb c, float width, const std::string& label, bool dotted = false) {
  vtkPlot* line = chart->AddPlot(vtkChart::LINE);
  line->SetInputData(xy_table(x, y, "x", label.empty() ? "y" : label), 0, 1);
  line->SetColor(c.r, c.g, c.b, 255);
  line->SetWidth(width);
  if (dotted) line->GetPen()->SetLineType(vtkPen::DOT_LINE);
  line->SetLabel(label.c_str());
  if (auto* points = vtkPlotPoints::SafeDownCast(line)) points->SetMarkerStyle(vtkPlotPoints::NONE);
  return line;
}

void style_axis(vtkAxis* axis, const std::string& title) {
  axis->SetTitle(title);
  axis->GetTitleProperties()->SetFontSize(16);
  axis->GetTitleProperties()->BoldOff();
  axis->GetLabelProperties()->SetFontSize(14);
}

void style_chart(vtkChart* chart, const std::string& title) {
  chart->SetTitle(title);
  chart->GetTitleProperties()->SetFontSize(17);
  chart->GetTitleProperties()->BoldOff();
}

void fixed_range(vtkAxis* axis, double lo, double hi) {
  axis->SetBehavior(vtkAxis::FIXED);
  axis->SetRange(lo, hi);
}

/// The figure with its default size where none was given.
Figure sized(Figure fig, int width, int height) {
  if (fig.width == 0) fig.width = width;
  if (fig.height == 0) fig.height = height;
  return fig;
}

/// A view of the figure's size on a white background, rendered off screen.
vtkSmartPointer<vtkContextView> new_view(const Figure& fig) {
  if (fig.width < 200 || fig.height < 150 || fig.width > 8000 || fig.height > 8000)
    throw InputError(strprintf("figure size %dx%d: use 200x150 to 8000x8000 pixels", fig.width,
                               fig.height));
  auto view = vtkSmartPointer<vtkContextView>::New();
  view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
  view->GetRenderWindow()->SetOffScreenRendering(1);
  view->GetRenderWindow()->SetSize(fig.width, fig.height);
  return view;
}

/// A line of text at pixel (x, y) in the renderer's overlay plane; top = anchored at its top.
void add_text(vtkContextView* view, const std::string& line, int x, int y, int size, bool centred,
              bool top) {
  vtkNew<vtkTextActor> text;
  text->SetInput(line.c_str());
  text->GetTextProperty()->SetFontSize(size);
  text->GetTextProperty()->SetColor(0.0, 0.0, 0.0);
  if (centred) text->GetTextProperty()->SetJustificationToCentered();
  if (top) text->GetTextProperty()->SetVerticalJustificationToTop();
  text->SetDisplayPosition(x, y);
  view->GetRenderer()->AddActor2D(text);
}

/// The figure title centred at the top.
void add_figure_title(vtkContextView* view, const Figure& fig) {
  if (!fig.title.empty()) add_text(view, fig.title, fig.width / 2, fig.height - 8, 20, true, true);
}

/// Renders and writes the PNG atomically (a temporary file, then a rename).
void save_png(vtkContextView* view, const std::string& path) {
  view->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(view->GetRenderWindow());
  grab->ReadFrontBufferOff();
  grab->Update();
  const std::string tmp = path + ".tmp";
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(tmp.c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  std::error_code ec;
  if (writer->GetErrorCode() != 0 || !fs::exists(tmp) || fs::file_size(tmp, ec) == 0) {
    fs::remove(tmp, ec);
    throw RuntimeFailure("cannot write the figure '" + path + "' (check the directory exists and is writable)");
  }
  fs::rename(tmp, path, ec);
  if (ec) throw RuntimeFailure("cannot write the figure '" + path + "': " + ec.message());
}

void check_figure_path(const Figure& fig) {
  const fs::path p(fig.path);
  if (p.extension() != ".png")
    throw InputError("--output " + fig.path + ": the figure is a PNG; name it *.png");
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(dir))
    throw InputError("--output " + fig.path + ": the folder '" + dir.string() + "' does not exist");
}

/// Samples of (t, v) with t in [t1, t2].
void window(const std::vector<double>& t, const std::vector<double>& v, double t1, double t2,
            std::vector<double>& wt, std::vector<double>& wv) {
  wt.clear();
  wv.clear();
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= t1 && t[k] <= t2) {
      wt.push_back(t[k]);
      wv.push_back(v[k]);
    }
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v)
    if (std::isfinite(x)) m = std::max(m, std::fabs(x));
  return m;
}

/// Engineering-style scale: the power of 1000 that brings m into [1, 1000), and its prefix.
std::pair<double, std::string> unit_scale(double m, const std::string& unit) {
  static const char* prefixes[] = {"p", "n", "µ", "m", "", "k"};
  if (!(m > 0.0)) return {1.0, unit};
  int e = static_cast<int>(std::floor(std::log10(m) / 3.0));
  e = std::clamp(e, -4, 1);
  return {std::pow(1000.0, -e), std::string(prefixes[e + 4]) + unit};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Hodograms

RotationSense rotation_sense(const Hodogram& h) {
  RotationSense r;
  const std::size_t n = h.t.size();
  double area = 0.0, sxx = 0.0, syy = 0.0, sxy = 0.0;
  for (std::size_t k = 0; k + 1 < n; ++k)
    area += 0.5 * (h.horizontal[k] * h.vertical[k + 1] - h.vertical[k] * h.horizontal[k + 1]);
  for (std::size_t k = 0; k < n; ++k) {
    sxx += h.horizontal[k] * h.horizontal[k];
    syy += h.vertical[k] * h.vertical[k];
    sxy += h.horizontal[k] * h.vertical[k];
  }
  // Principal axes of the second-moment matrix: their ratio is the ellipticity of the path.
  const double mean = 0.5 * (sxx + syy), dev = std::sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
  r.ellipticity = mean + dev > 0 ? std::sqrt(std::max(0.0, mean - dev) / (mean + dev)) : 0.0;
  r.signed_area = area;
  if (!(mean > 0.0)) {  // every sample zero: there is no path to call linear or elliptical
    r.sense = "no motion";
    return r;
  }
  if (r.ellipticity < 0.05) {  // a line (a body wave): no sense of rotation to speak of
    r.sense = "linear";
    return r;
  }
  r.sense = area > 0 ? "counter-clockwise" : "clockwise";
  // A wave travelling in +x is retrograde when the path turns counter-clockwise (moving back,
  // towards -x, at its top); in -x when it turns clockwise.
  if (h.propagation != 0)
    r.mode = (area > 0) == (h.propagation > 0) ? "retrograde" : "prograde";
  return r;
}

void plot_hodograms(const Figure& figure, const std::vector<Hodogram>& panels) {
  check_figure_path(figure);
  if (panels.empty()) throw InputError("no receivers to plot");
  const int n = static_cast<int>(panels.size());
  const int cols = std::min(n, 4), rows = (n + cols - 1) / cols;
  const float key_h = 26.0f;  // the colour key line at the bottom
  const Figure fig = sized(figure, std::max(480 * cols, 900), 450 * rows + (figure.title.empty() ? 0 : 36) + 26);
  auto view = new_view(fig);
  const float title_h = fig.title.empty() ? 0.0f : 36.0f;
  const float cell_w = static_cast<float>(fig.width) / static_cast<float>(cols);
  const float cell_h = (static_cast<float>(fig.height) - title_h - key_h) / static_cast<float>(rows);
  const float side = std::min(cell_w, cell_h);
  if (side < 160.0f)
    throw InputError(strprintf("%d panels do not fit in %dx%d pixels; use --size with at least "
                               "%d pixels per panel", n, fig.width, fig.height, 160));
  double extent = 0.0;  // one scale for all panels: amplitudes compare across receivers
  for (const Hodogram& h : panels) extent = std::max({extent, max_abs(h.horizontal), max_abs(h.vertical)});
  if (!(extent > 0.0)) extent = 1.0;
  const auto [scale, unit] = unit_scale(extent, panels.front().unit);
  const double lim = 1.08 * extent * scale;
  for (int p = 0; p < n; ++p) {
    const Hodogram& h = panels[static_cast<std::size_t>(p)];
    if (h.t.size() < 3) throw InputError("receiver " + h.name + ": fewer than 3 samples in the window");
    vtkNew<vtkChartXY> chart;
    chart->SetAutoSize(false);
    const int c = p % cols, r = p / cols;
    chart->SetSize(vtkRectf(static_cast<float>(c) * cell_w + 0.5f * (cell_w - side),
                            key_h + static_cast<float>(rows - 1 - r) * cell_h + 0.5f * (cell_h - side),
                            side, side));
    const RotationSense s = rotation_sense(h);
    style_chart(chart, h.name + ": " + s.sense + (s.mode.empty() ? "" : ", " + s.mode) +
                           strprintf(", axes %.2f", s.ellipticity));
    std::vector<double> x(h.t.size()), y(h.t.size());
    for (std::size_t k = 0; k < h.t.size(); ++k) {
      x[k] = h.horizontal[k] * scale;
      y[k] = h.vertical[k] * scale;
    }
    // The path coloured by time (blue early, red late).
    auto table = xy_table(x, y);
    vtkNew<vtkDoubleArray> time;
    time->SetName("t");
    for (double t : h.t) time->InsertNextValue(t);
    table->AddColumn(time);
    vtkNew<vtkLookupTable> lut;
    lut->SetHueRange(0.667, 0.0);
    lut->SetTableRange(h.t.front(), h.t.back());
    lut->Build();
    // A thin grey line for continuity, and the samples as dots coloured by time on top.
    add_line(chart, x, y, {170, 170, 170}, 1.0f, "");
    auto* path = vtkPlotPoints::SafeDownCast(chart->AddPlot(vtkChart::POINTS));
    path->SetInputData(table, 0, 1);
    path->SetMarkerStyle(vtkPlotPoints::CIRCLE);
    path->SetMarkerSize(4.0f);
    path->SetLookupTable(lut);
    path->SelectColorArray("t");
    path->ScalarVisibilityOn();
    // Start mark.
    auto* start = vtkPlotPoints::SafeDownCast(chart->AddPlot(vtkChart::POINTS));
    start->SetInputData(xy_table({x.front()}, {y.front()}), 0, 1);
    start->SetColor(0, 0, 0, 255);
    start->SetMarkerStyle(vtkPlotPoints::SQUARE);
    start->SetMarkerSize(10.0f);
    // Arrow head at the largest motion, pointing along the path.
    std::size_t kmax = 1;
    for (std::size_t k = 1; k + 1 < x.size(); ++k)
      if (std::hypot(x[k], y[k]) > std::hypot(x[kmax], y[kmax])) kmax = k;
    const double dx = x[kmax + 1] - x[kmax - 1], dy = y[kmax + 1] - y[kmax - 1];
    const double len = std::hypot(dx, dy);
    if (len > 0) {
      const double ux = dx / len, uy = dy / len, a = 0.09 * lim, c30 = std::cos(0.45), s30 = std::sin(0.45);
      const double tx = x[kmax], ty = y[kmax];
      add_line(chart, {tx - a * (c30 * ux - s30 * uy), tx, tx - a * (c30 * ux + s30 * uy)},
               {ty - a * (s30 * ux + c30 * uy), ty, ty - a * (-s30 * ux + c30 * uy)}, {0, 0, 0},
               3.0f, "");
    }
    fixed_range(chart->GetAxis(vtkAxis::BOTTOM), -lim, lim);
    fixed_range(chart->GetAxis(vtkAxis::LEFT), -lim, lim);
    style_axis(chart->GetAxis(vtkAxis::BOTTOM), "horizontal (" + unit + ")");
    style_axis(chart->GetAxis(vtkAxis::LEFT), "vertical (" + unit + ")");
    chart->SetShowLegend(false);
    view->GetScene()->AddItem(chart);
  }
  add_figure_title(view, fig);
  add_text(view,
           strprintf("colour: time from blue (%.4g s) to red (%.4g s); square: start; arrow: motion at "
                     "the largest amplitude; axes: minor/major; x right, y up",
                     panels.front().t.front(), panels.front().t.back()),
           10, 6, 13, false, false);
  save_png(view, fig.path);
}

// ---------------------------------------------------------------------------------------------
// Waveform overlay

std::vector<double> plot_overlay(const Figure& figure, const std::vector<Waveform>& waves,
                                 const std::string& quantity, double t1, double t2) {
  check_figure_path(figure);
  const Figure fig = sized(figure, 1200, 800);
  if (waves.size() < 2) throw InputError("an overlay needs at least two seismograms");
  const Waveform& ref = waves.front();
  double extent = 0.0;
  for (const Waveform& w : waves) {
    std::vector<double> wt, wv;
    window(w.t, w.v, t1, t2, wt, wv);
    extent = std::max(extent, max_abs(wv));
  }
  const auto [scale, unit] = unit_scale(extent, quantity.find('u') == 0 ? "m" : "m/s");
  auto view = new_view(fig);
  vtkNew<vtkChartXY> top, bottom;
  const float W = static_cast<float>(fig.width), H = static_cast<float>(fig.height);
  top->SetAutoSize(false);
  bottom->SetAutoSize(false);
  top->SetSize(vtkRectf(0.0f, 0.36f * H, W, 0.64f * H));
  bottom->SetSize(vtkRectf(0.0f, 0.0f, W, 0.36f * H));
  style_chart(top, fig.title);
  style_chart(bottom, "difference from " + ref.label);
  std::vector<double> misfits;
  std::vector<double> rt, rv;
  window(ref.t, ref.v, t1, t2, rt, rv);
  if (rt.size() < 2)
    throw InputError(strprintf("%s: fewer than 2 samples in the window [%s, %s] s", ref.label.c_str(),
                               num(t1).c_str(), num(t2).c_str()));
  for (double& v : rv) v *= scale;
  double diff_extent = 0.0;
  for (std::size_t k = 1; k < waves.size(); ++k) {
    const Waveform& w = waves[k];
    const WaveformFit fit = compare_waveforms({&w.t, &w.v}, {&ref.t, &ref.v}, t1, t2, 0.0);
    misfits.push_back(fit.relative_l2);
    std::vector<double> wt, wv;
    window(w.t, w.v, t1, t2, wt, wv);
    for (double& v : wv) v *= scale;
    add_line(top, wt, wv, palette(k - 1), 2.0f,
             strprintf("%s (misfit %.2f %%)", w.label.c_str(), 100.0 * fit.relative_l2));
    // Difference on the reference's samples (the trace interpolated there).
    std::vector<double> d(rt.size());
    for (std::size_t i = 0; i < rt.size(); ++i)
      d[i] = interpolate_trace({&w.t, &w.v}, rt[i]) * scale - rv[i];
    diff_extent = std::max(diff_extent, max_abs(d));
    add_line(bottom, rt, d, palette(k - 1), 1.5f, w.label + " - " + ref.label);
  }
  add_line(top, rt, rv, {0, 0, 0}, 2.0f, ref.label + " (reference)", true);
  top->SetShowLegend(true);
  top->GetLegend()->SetHorizontalAlignment(vtkChartLegend::RIGHT);
  top->GetLegend()->SetVerticalAlignment(vtkChartLegend::TOP);
  top->GetLegend()->GetLabelProperties()->SetFontSize(14);
  for (vtkChartXY* c : {top.GetPointer(), bottom.GetPointer()}) {
    fixed_range(c->GetAxis(vtkAxis::BOTTOM), t1, t2);
    style_axis(c->GetAxis(vtkAxis::BOTTOM), "t (s)");
  }
  const double lim = 1.1 * extent * scale;
  fixed_range(top->GetAxis(vtkAxis::LEFT), -lim, lim);
  style_axis(top->GetAxis(vtkAxis::LEFT), quantity + " (" + unit + ")");
  // The difference panel keeps the waveform scale when the difference is small, so its size
  // reads directly against the traces; a large difference gets its own range.
  const double dlim = diff_extent > 0.5 * lim ? 1.1 * diff_extent : 0.5 * lim;
  fixed_range(bottom->GetAxis(vtkAxis::LEFT), -dlim, dlim);
  style_axis(bottom->GetAxis(vtkAxis::LEFT), "difference (" + unit + ")");
  view->GetScene()->AddItem(top);
  view->GetScene()->AddItem(bottom);
  save_png(view, fig.path);
  return misfits;
}

// ---------------------------------------------------------------------------------------------
// Record section

double arrival_time(const ArrivalLine& a, const std::vector<SectionTrace>& traces, double offset) {
  if (traces.empty()) throw InputError("no receivers for the arrival lines");
  std::vector<const SectionTrace*> sorted;
  for (const SectionTrace& s : traces) sorted.push_back(&s);
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const SectionTrace* p, const SectionTrace* q) { return p->offset < q->offset; });
  // The segment of the receiver line holding `offset` (the first or last one beyond the ends);
  // a single receiver: its own position.
  Vec2 p = sorted.front()->position;
  if (sorted.size() > 1) {
    std::size_t k = 1;
    while (k + 1 < sorted.size() && sorted[k]->offset < offset) ++k;
    const SectionTrace *lo = sorted[k - 1], *hi = sorted[k];
    const double span = hi->offset - lo->offset;
    const double w = span > 0 ? (offset - lo->offset) / span : 0.0;
    p = {lo->position.x + w * (hi->position.x - lo->position.x),
         lo->position.y + w * (hi->position.y - lo->position.y)};
  }
  return std::hypot(p.x - a.source.x, p.y - a.source.y) / a.speed + a.t_shift;
}

std::vector<double> section_gains(const std::vector<SectionTrace>& traces, double t1, double t2,
                                  double overlap, SectionScaling scaling) {
  std::vector<double> offsets;
  for (const SectionTrace& s : traces) offsets.push_back(s.offset);
  std::sort(offsets.begin(), offsets.end());
  std::vector<double> steps;
  for (std::size_t k = 1; k < offsets.size(); ++k)
    if (offsets[k] > offsets[k - 1]) steps.push_back(offsets[k] - offsets[k - 1]);
  std::sort(steps.begin(), steps.end());
  const double step = steps.empty() ? 1.0 : steps[steps.size() / 2];
  std::vector<double> peaks;
  double peak = 0.0;
  for (const SectionTrace& s : traces) {
    std::vector<double> wt, wv;
    window(s.t, s.v, t1, t2, wt, wv);
    peaks.push_back(max_abs(wv));
    peak = std::max(peak, peaks.back());
  }
  std::vector<double> gains;
  for (double p : peaks) {
    const double ref = scaling == SectionScaling::trace ? p : peak;
    gains.push_back(ref > 0 ? overlap * step / ref : 1.0);  // a silent trace: drawn flat
  }
  return gains;
}

void plot_record_section(const Figure& figure, const std::vector<SectionTrace>& traces,
                         const std::string& quantity, double t1, double t2, double overlap,
                         SectionScaling scaling, const std::vector<ArrivalLine>& arrivals) {
  check_figure_path(figure);
  const Figure fig = sized(figure, 1200, 900);
  if (traces.empty()) throw InputError("no receivers to plot");
  if (!(overlap > 0.0 && overlap <= 20.0)) throw InputError("--overlap must lie in (0, 20]");
  std::vector<double> offsets;
  for (const SectionTrace& s : traces) offsets.push_back(s.offset);
  std::sort(offsets.begin(), offsets.end());
  std::vector<double> steps;
  for (std::size_t k = 1; k < offsets.size(); ++k)
    if (offsets[k] > offsets[k - 1]) steps.push_back(offsets[k] - offsets[k - 1]);
  std::sort(steps.begin(), steps.end());
  const double step = steps.empty() ? 1.0 : steps[steps.size() / 2];
  const std::vector<double> gains = section_gains(traces, t1, t2, overlap, scaling);
  auto view = new_view(fig);
  vtkNew<vtkChartXY> chart;
  style_chart(chart, fig.title.empty() ? quantity + " record section" : fig.title);
  for (std::size_t k = 0; k < traces.size(); ++k) {
    std::vector<double> wt, wv;
    window(traces[k].t, traces[k].v, t1, t2, wt, wv);
    for (double& v : wv) v = traces[k].offset + gains[k] * v;
    add_line(chart, wt, wv, {0, 0, 0}, 1.5f, "");
  }
  const double lo = offsets.front() - 1.2 * overlap * step, hi = offsets.back() + 1.2 * overlap * step;
  for (std::size_t a = 0; a < arrivals.size(); ++a) {
    const ArrivalLine& al = arrivals[a];
    std::vector<double> lt, lx;
    for (int k = 0; k <= 400; ++k) {
      const double x = lo + (hi - lo) * k / 400.0;
      const double t = arrival_time(al, traces, x);
      if (t >= t1 && t <= t2) {
        lt.push_back(t);
        lx.push_back(x);
      }
    }
    // Orange, pink, blue, yellow: apart from each other and from the black traces.
    static constexpr std::size_t order[] = {1, 3, 0, 4, 2, 5};
    if (lt.size() > 1) add_line(chart, lt, lx, palette(order[a % 6]), 2.5f, al.label, true);
  }
  // The traces' names on the offset axis, at their offsets (every k-th when they would crowd:
  // at least 16 pixels apart).
  {
    const double px_per_step = step / (hi - lo) * 0.85 * fig.height;
    const std::size_t every = static_cast<std::size_t>(std::max(1.0, std::ceil(16.0 / std::max(px_per_step, 1e-9))));
    std::vector<std::size_t> order(traces.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t p, std::size_t q) { return traces[p].offset < traces[q].offset; });
    vtkNew<vtkDoubleArray> ticks;
    vtkNew<vtkStringArray> names;
    for (std::size_t k = 0; k < order.size(); k += every) {
      ticks->InsertNextValue(traces[order[k]].offset);
      names->InsertNextValue(traces[order[k]].label + "  " + num(traces[order[k]].offset));
    }
    chart->GetAxis(vtkAxis::LEFT)->SetCustomTickPositions(ticks, names);
  }
  chart->SetShowLegend(!arrivals.empty());
  if (!arrivals.empty()) {
    chart->GetLegend()->SetHorizontalAlignment(vtkChartLegend::RIGHT);
    chart->GetLegend()->SetVerticalAlignment(vtkChartLegend::BOTTOM);
    chart->GetLegend()->GetLabelProperties()->SetFontSize(14);
  }
  fixed_range(chart->GetAxis(vtkAxis::BOTTOM), t1, t2);
  fixed_range(chart->GetAxis(vtkAxis::LEFT), lo, hi);
  style_axis(chart->GetAxis(vtkAxis::BOTTOM), "t (s)");
  const char* unit = quantity[0] == 'u' ? "m" : "m/s";
  style_axis(chart->GetAxis(vtkAxis::LEFT),
             scaling == SectionScaling::trace
                 ? std::string("receiver, offset (m); each trace scaled to its own peak")
                 : strprintf("receiver, offset (m); traces x %.3g m per %s", gains.front(), unit));
  view->GetScene()->AddItem(chart);
  save_png(view, fig.path);
}

// ---------------------------------------------------------------------------------------------
// Snapshots

namespace {

vtkSmartPointer<vtkDataSet> read_snapshot(const std::string& path) {
  if (!fs::is_regular_file(path)) throw InputError(path + ": no such file");
  const std::string ext = fs::path(path).extension().string();
  if (ext != ".vtp" && ext != ".vti" && ext != ".vtu")
    throw InputError(path + ": a snapshot is a .vtp, .vti or .vtu file (for a .pvd series, give --time)");
  vtkNew<vtkXMLGenericDataObjectReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  auto* data = vtkDataSet::SafeDownCast(reader->GetOutput());
  if (!data || data->GetNumberOfPoints() == 0)
    throw InputError(path + ": not a readable VTK XML snapshot (or it has no points)");
  return data;
}

}  // namespace

std::vector<std::string> snapshot_arrays(const std::string& path) {
  const auto data = read_snapshot(path);
  std::vector<std::string> names;
  vtkPointData* pd = data->GetPointData();
  for (int k = 0; k < pd->GetNumberOfArrays(); ++k) names.emplace_back(pd->GetArrayName(k));
  return names;
}

Raster raster_snapshot(const std::string& path, const std::string& array,
                       const std::string& component, double spacing) {
  const auto data = read_snapshot(path);
  vtkDataArray* values = data->GetPointData()->GetArray(array.c_str());
  if (!values) {
    std::string list;
    for (const auto& n : snapshot_arrays(path)) list += (list.empty() ? "" : ", ") + n;
    throw InputError(path + ": no point array '" + array + "'; it has: " + list);
  }
  const int nc = values->GetNumberOfComponents();
  if (nc == 1 && !component.empty())
    throw InputError("--component " + component + ": '" + array + "' is a scalar array; drop "
                     "--component (it applies to vector arrays)");
  const std::string picked = nc == 1 ? "" : component.empty() ? "y" : component;
  int comp = -1;  // -1: magnitude
  if (nc == 1 || picked == "x") comp = 0;
  else if (picked == "y") comp = 1;
  else if (picked != "magnitude")
    throw InputError("--component " + component + ": use x, y or magnitude (of a vector array)");
  auto value_of = [&](vtkIdType k) {
    if (comp >= 0) return values->GetComponent(k, comp);
    const double a = values->GetComponent(k, 0), b = nc > 1 ? values->GetComponent(k, 1) : 0.0;
    return std::hypot(a, b);
  };
  double b[6];
  data->GetBounds(b);
  const vtkIdType n = data->GetNumberOfPoints();
  Raster r;
  r.component = picked;
  if (!(spacing > 0) && data->GetNumberOfCells() > 0 && data->GetCellType(0) == VTK_QUAD) {
    // Quads whose nodes fill a regular grid (FDM snapshots): the grid's own spacing, so each
    // node is one pixel.
    double cb[6];
    data->GetCell(0)->GetBounds(cb);
    const double h = cb[1] - cb[0];
    if (h > 0 && std::fabs((cb[3] - cb[2]) - h) < 1e-9 * h) {
      const double nx = std::round((b[1] - b[0]) / h) + 1, ny = std::round((b[3] - b[2]) / h) + 1;
      if (nx * ny == static_cast<double>(n)) spacing = h;
    }
  }
  if (auto* image = vtkImageData::SafeDownCast(data)) {  // a grid: its own nodes are pixels
    int dims[3];
    double origin[3], sp[3];
    image->GetDimensions(dims);
    image->GetOrigin(origin);
    image->GetSpacing(sp);
    r.nx = dims[0];
    r.ny = dims[1];
    r.x0 = origin[0];
    r.y0 = origin[1];
    r.dx = sp[0];
    r.dy = sp[1];
    r.value.resize(static_cast<std::size_t>(n));
    for (vtkIdType k = 0; k < n; ++k) r.value[static_cast<std::size_t>(k)] = value_of(k);
  } else {
    // Points binned into pixels of the particle spacing (mean of the points in a pixel).
    double h = spacing;
    if (!(h > 0)) h = std::sqrt((b[1] - b[0]) * (b[3] - b[2]) / static_cast<double>(n));
    if (!(h > 0)) throw InputError(path + ": the points span no area");
    r.dx = r.dy = h;
    r.nx = static_cast<int>(std::floor((b[1] - b[0]) / h)) + 1;
    r.ny = static_cast<int>(std::floor((b[3] - b[2]) / h)) + 1;
    if (static_cast<double>(r.nx) * r.ny > 6e7)
      throw InputError(strprintf("%s: a raster of %d x %d pixels is too large; give a larger --spacing",
                                 path.c_str(), r.nx, r.ny));
    r.x0 = b[0];
    r.y0 = b[2];
    std::vector<double> sum(static_cast<std::size_t>(r.nx) * r.ny, 0.0);
    std::vector<int> count(sum.size(), 0);
    for (vtkIdType k = 0; k < n; ++k) {
      double p[3];
      data->GetPoint(k, p);
      const int i = std::clamp(static_cast<int>(std::lround((p[0] - r.x0) / h)), 0, r.nx - 1);
      const int j = std::clamp(static_cast<int>(std::lround((p[1] - r.y0) / h)), 0, r.ny - 1);
      const std::size_t q = static_cast<std::size_t>(i) + static_cast<std::size_t>(r.nx) * j;
      sum[q] += value_of(k);
      ++count[q];
    }
    r.value.assign(sum.size(), NAN);
    for (std::size_t q = 0; q < sum.size(); ++q)
      if (count[q]) r.value[q] = sum[q] / count[q];
  }
  // Outline: the top of the filled pixels in each column, then down the sides and along the
  // bottom (a cavity or an overhang is not traced).
  std::vector<Vec2> top;
  for (int i = 0; i < r.nx; ++i)
    for (int j = r.ny - 1; j >= 0; --j)
      if (std::isfinite(r.value[static_cast<std::size_t>(i) + static_cast<std::size_t>(r.nx) * j])) {
        top.push_back({r.x0 + i * r.dx, r.y0 + (j + 0.5) * r.dy});
        break;
      }
  if (!top.empty()) {
    std::vector<Vec2> outline{{r.x0 - 0.5 * r.dx, r.y0 - 0.5 * r.dy}, {r.x0 - 0.5 * r.dx, top.front().y}};
    outline.insert(outline.end(), top.begin(), top.end());
    const double xe = r.x0 + (r.nx - 0.5) * r.dx;
    outline.push_back({xe, top.back().y});
    outline.push_back({xe, r.y0 - 0.5 * r.dy});
    outline.push_back(outline.front());
    r.outline.push_back(std::move(outline));
  }
  return r;
}

void plot_snapshot(const Figure& figure, const Raster& raster, const std::string& field_label,
                   double range, bool sequential) {
  check_figure_path(figure);
  // Default size: equal scales on x and y (the plot area is the figure less about 190 px of
  // axes and colour bar across and 110 px of title and axis down).
  const double aspect = (raster.ny * raster.dy) / (raster.nx * raster.dx);
  const Figure fig = sized(figure, 1200, static_cast<int>(std::clamp(1010.0 * aspect + 110.0, 300.0, 2400.0)));
  if (!(range > 0.0) || !std::isfinite(range))
    throw InputError("the colour range must be a positive number (the field may be zero everywhere; give --range)");
  vtkNew<vtkImageData> image;
  image->SetDimensions(raster.nx, raster.ny, 1);
  image->SetOrigin(raster.x0, raster.y0, 0.0);
  image->SetSpacing(raster.dx, raster.dy, 1.0);
  image->AllocateScalars(VTK_DOUBLE, 1);
  auto* px = static_cast<double*>(image->GetScalarPointer());
  std::copy(raster.value.begin(), raster.value.end(), px);
  vtkNew<vtkColorTransferFunction> colours;
  if (sequential) {  // [0, range]: white (at rest) - yellow - orange - red - dark red
    colours->AddRGBPoint(0.0, 1.0, 1.0, 1.0);
    colours->AddRGBPoint(0.25 * range, 1.0, 0.93, 0.50);
    colours->AddRGBPoint(0.5 * range, 0.99, 0.62, 0.24);
    colours->AddRGBPoint(0.75 * range, 0.89, 0.20, 0.11);
    colours->AddRGBPoint(range, 0.50, 0.0, 0.15);
  } else {  // symmetric blue - white - red
    colours->AddRGBPoint(-range, 0.02, 0.19, 0.58);
    colours->AddRGBPoint(-0.5 * range, 0.26, 0.58, 0.76);
    colours->AddRGBPoint(0.0, 1.0, 1.0, 1.0);
    colours->AddRGBPoint(0.5 * range, 0.84, 0.38, 0.30);
    colours->AddRGBPoint(range, 0.40, 0.0, 0.12);
  }
  colours->SetNanColor(0.85, 0.85, 0.85);
  colours->ClampingOn();
  auto view = new_view(fig);
  vtkNew<vtkChartHistogram2D> chart;
  chart->SetInputData(image);
  chart->SetTransferFunction(colours);
  style_chart(chart, fig.title.empty() ? field_label : fig.title);
  for (const auto& line : raster.outline) {
    std::vector<double> x, y;
    for (const Vec2& p : line) {
      x.push_back(p.x);
      y.push_back(p.y);
    }
    add_line(chart, x, y, {0, 0, 0}, 1.5f, "");
  }
  const double xl = raster.x0 - 0.5 * raster.dx, xr = raster.x0 + (raster.nx - 0.5) * raster.dx;
  const double yb = raster.y0 - 0.5 * raster.dy, yt = raster.y0 + (raster.ny - 0.5) * raster.dy;
  fixed_range(chart->GetAxis(vtkAxis::BOTTOM), xl, xr);
  fixed_range(chart->GetAxis(vtkAxis::LEFT), yb, yt);
  style_axis(chart->GetAxis(vtkAxis::BOTTOM), "x (m)");
  style_axis(chart->GetAxis(vtkAxis::LEFT), "y (m)");
  view->GetScene()->AddItem(chart);
  save_png(view, fig.path);
}

}  // namespace hpmseis::postproc
