#include "match/recognize_frame.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "geometry/error.h"

namespace mv {

void FrameRecognitionOptions::validate() const {
  recognize.validate();
  if (coregister < 1) throw InputError("<recognize>", "coregister", "must be at least 1");
  if (!(max_total > 0 && max_total <= 1)) throw InputError("<recognize>", "max_total", "must be in (0, 1]");
}

FrameRecognition recognize_frame(const MatchInputs& in, const std::vector<LibraryModel>& library, const FrameRecognitionOptions& o,
                                 const RecognitionMonitor& monitor) {
  o.validate();
  std::optional<std::size_t> ladar;
  for (std::size_t i = 0; i < in.rig.sensors().size() && !ladar; ++i)  // the first, whose data match_inputs takes
    if (in.rig.sensor(i).kind == SensorKind::range && in.rig.sensor(i).is_pinhole()) ladar = i;
  if (!ladar || !in.data.range) throw InputError(in.source, "sensors", "recognition on the paper's rig needs a LADAR image");
  const RigSensor& sensor = in.rig.sensor(*ladar);
  const Rigid3 world_from_ladar = in.rig.sensor_from_world(*ladar).inverse();
  const std::vector<Eigen::Vector3f> cloud = range_image_points(sensor.model, world_from_ladar, *in.data.range);
  RecognizeOptions ro = o.recognize;
  if (ro.detect.angular_spacing_rad == 0) ro.detect.angular_spacing_rad = angular_spacing_of(sensor.model);
  FrameRecognition out;
  out.range = recognize_in_points(cloud, world_from_ladar.translation, library, ro, {}, monitor);
  const auto t0 = std::chrono::steady_clock::now();
  const Rigid3& platform_from_world = in.rig.platform_from_world();
  const auto to_coregister = [&](const RecognizedCandidate& c) {
    if (c.verdict == MatchVerdict::no_match) return std::size_t{0};
    return std::min(c.ranked.size(), static_cast<std::size_t>(o.coregister));
  };
  int total = 0, done = 0;
  for (const RecognizedCandidate& c : out.range.candidates) total += static_cast<int>(to_coregister(c));
  for (std::size_t ci = 0; ci < out.range.candidates.size(); ++ci) {
    const RecognizedCandidate& c = out.range.candidates[ci];
    std::vector<CoregisteredHypothesis> list;
    for (std::size_t k = 0; k < to_coregister(c) && !monitor.cancelled(); ++k) {
      const RecognitionHypothesis& h = c.ranked[k];
      ++done;
      if (h.see_through > ro.max_see_through) continue;  // the range data already refuse it
      // The start: the platform moved so that the model sits at the hypothesis's pose
      // (the inputs' world_from_model kept, as the truth's is).
      MatchInputs at = in;
      at.rig.set_platform_from_world(platform_from_world * h.world_from_model * in.world_from_model.inverse());
      MatchOptions mo = o.match;
      mo.init = MatchInit::pose;
      CoregisteredHypothesis ch;
      ch.model = h.model;
      ch.name = h.name;
      try {
        ch.result = match_frame(*library[h.model].model, at, mo, {}, monitor.cancel);
      } catch (const InputError&) {
        continue;  // outside every sensor's view from there
      }
      if (ch.result.search.cancelled) break;  // a partial match does not rank
      ch.total = ch.result.search.terms.total;
      ch.world_from_model = platform_from_world.inverse() * ch.result.rig.platform_from_world() * in.world_from_model;
      RecognitionEvent e;
      e.stage = RecognitionEvent::Stage::coregistered;
      e.candidate = ci, e.model = h.model;
      e.world_from_model = ch.world_from_model;
      e.error = ch.total;
      e.done = done, e.total = total;
      monitor.report(e);
      list.push_back(std::move(ch));
    }
    std::stable_sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.total < b.total; });
    out.verdicts.push_back(list.empty()                     ? c.verdict
                           : list.front().total > o.max_total ? MatchVerdict::no_match
                                                              : list.front().result.confidence.verdict);
    out.coregistered.push_back(std::move(list));
  }
  out.seconds_coregister = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.range.cancelled = monitor.cancelled();
  return out;
}

Recognition ranked_by_coregistration(const FrameRecognition& fr) {
  Recognition r = fr.range;
  for (std::size_t c = 0; c < r.candidates.size() && c < fr.coregistered.size(); ++c) {
    const auto& list = fr.coregistered[c];
    if (list.empty()) continue;
    std::vector<RecognitionHypothesis> ranked;
    for (const CoregisteredHypothesis& ch : list) {
      RecognitionHypothesis h;
      h.model = ch.model, h.name = ch.name, h.world_from_model = ch.world_from_model, h.error = ch.total, h.refined = true, h.coregistered = true;
      ranked.push_back(h);
    }
    r.candidates[c].ranked = std::move(ranked);
    r.candidates[c].verdict = fr.verdicts[c];
    if (fr.verdicts[c] == MatchVerdict::no_match) r.candidates[c].reason = "the coregistration's total error is above max_total";
    else r.candidates[c].reason = list.front().result.confidence.reason;
  }
  r.seconds_refine += fr.seconds_coregister;
  r.verdict = frame_verdict(r.candidates);
  return r;
}

}  // namespace mv
