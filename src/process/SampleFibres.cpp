// The sparse neural fibres (channel 0) and the striated muscle (channel 2).
//
// Fibres are random walks steered through waypoints, like axons following
// guidance cues: retinal axons leave each eye, cross at the chiasm and end in
// bushy arbors in the opposite tectum; tectal neurons send dendrites into the
// neuropil and axons back to the hindbrain; a few long tracts run along the
// hindbrain, one pair much thicker. Radius and brightness drift along each
// fibre, and arbors carry varicosities (boutons).
//
// Muscles are bundles of parallel fibres in the ventral head, each fibre a
// chain of tapered tubes whose striation phase is shared by the bundle, as
// sarcomeres of neighbouring fibres line up.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include <glm/geometric.hpp>

#include "process/SampleAnatomy.h"

namespace fluxel::sample {
namespace {

using glm::dvec3;

struct Style {
  double radius = 0.5;                 // µm, the fibre's typical radius
  float intensity = 300;               // before blur, in output counts
  double steer = 0.0;                  // pull towards the target per step; 0 wanders freely
  double wiggle = 0.3;                 // random turn per step
  double boutons = 0.0;                // chance per step of a varicosity
  double branching = 0.0;              // chance per step of a side branch
  int depth = 0;                       // generations of side branches allowed
  const Ellipsoid* confine = nullptr;  // turn back when leaving it
};

struct Tip {
  dvec3 p{0.0}, dir{1.0, 0.0, 0.0};
  double radius = 0.5;
  float intensity = 300;
};

class Grower {
 public:
  Grower(const Frame& frame, const Ellipsoid& head, Rng& rng, ChannelScene& out)
      : f_(frame),
        head_(head),
        rng_(rng),
        out_(out),
        step_(std::max(2.5 * frame.scale, 1.5 * frame.lateral)) {}

  Tip start(const dvec3& p, const dvec3& towards, const Style& s) const {
    Tip t;
    t.p = p;
    const dvec3 d = towards - p;
    t.dir = glm::dot(d, d) > 0 ? glm::normalize(d) : dvec3(1, 0, 0);
    t.radius = s.radius;
    t.intensity = s.intensity;
    return t;
  }

  // Walks from `tip` towards `target` (or freely, when steer is 0) until
  // within a step of it or `length` µm walked; returns where it ended.
  Tip grow(Tip tip, const dvec3& target, double length, const Style& s) {
    for (double walked = 0; walked < length; walked += step_) {
      const dvec3 to = target - tip.p;
      const double dist = std::sqrt(glm::dot(to, to));
      if (s.steer > 0 && dist < step_) {
        break;
      }
      dvec3 dir = tip.dir + s.wiggle * randomUnit(rng_);
      if (s.steer > 0) {
        dir += s.steer * to / dist;
      }
      // Fibres stay in their target region, or at least in the head.
      const Ellipsoid& region = s.confine ? *s.confine : head_;
      if (!region.contains(tip.p + dir * step_)) {
        dir += 0.8 * glm::normalize(region.center - tip.p);
      }
      dir = glm::normalize(dir);
      dvec3 next = tip.p + dir * step_;
      if (!f_.inside(next)) {
        // Bounce off the faces of the stack rather than leave it.
        for (int a = 0; a < 3; ++a) {
          if (next[a] < 0 || next[a] > f_.extent[a]) {
            dir[a] = -dir[a];
          }
        }
        next = tip.p + dir * step_;
        if (!f_.inside(next)) {
          break;
        }
      }
      // Thickness and brightness drift slowly within bounds.
      tip.radius =
          std::clamp(tip.radius * (1.0 + 0.08 * rng_.normal()), 0.6 * s.radius, 1.6 * s.radius);
      tip.intensity = std::clamp(tip.intensity * static_cast<float>(1.0 + 0.06 * rng_.normal()),
                                 0.5f * s.intensity, 1.3f * s.intensity);
      out_.tubes.push_back(makeTube(f_, tip.p, next, tip.radius, tip.intensity));
      if (s.boutons > 0 && rng_.chance(s.boutons)) {
        const double r = std::max(2.0 * tip.radius, f_.lateral);
        out_.blobs.push_back(
            makeBlob(f_, next, dvec3(r), glm::dmat3(1.0), tip.intensity * 1.1f, 0.0f, 0, 0.6));
      }
      if (s.depth > 0 && rng_.chance(s.branching)) {
        Tip child = tip;
        child.p = next;
        child.dir = glm::normalize(dir + 1.1 * randomUnit(rng_));
        child.radius *= 0.8;
        child.intensity *= 0.9f;
        Style cs = s;
        cs.steer = 0;
        cs.depth -= 1;
        const double reach = std::min(length - walked, 40.0 * f_.scale);
        grow(child, next, reach * rng_.uniform(0.2, 0.5), cs);
      }
      tip.p = next;
      tip.dir = dir;
    }
    return tip;
  }

  // A terminal tree: a free branch that forks into two or three, `depth`
  // times, each generation shorter and thinner.
  void arbor(Tip tip, double length, int depth, const Style& s) {
    const Tip end = grow(tip, tip.p, length, s);
    if (depth == 0) {
      return;
    }
    const int forks = rng_.chance(0.3) ? 3 : 2;
    for (int i = 0; i < forks; ++i) {
      Tip child = end;
      child.dir = glm::normalize(end.dir + 0.9 * randomUnit(rng_));
      child.radius *= 0.85;
      arbor(child, length * 0.75, depth - 1, s);
    }
  }

  // Follows the waypoints in order, then returns the tip.
  Tip follow(Tip tip, std::initializer_list<dvec3> waypoints, const Style& s) {
    for (const dvec3& w : waypoints) {
      const double dist = std::sqrt(glm::dot(w - tip.p, w - tip.p));
      tip = grow(tip, w, 3.0 * dist + step_, s);
    }
    return tip;
  }

 private:
  const Frame& f_;
  const Ellipsoid& head_;
  Rng& rng_;
  ChannelScene& out_;
  double step_;
};

// A random point inside an ellipsoid, scaled by `fraction` towards its centre.
dvec3 pointIn(Rng& rng, const Ellipsoid& e, double fraction = 1.0) {
  for (;;) {
    const dvec3 u = randomVector(rng, -1.0, 1.0);
    if (glm::dot(u, u) <= 1.0) {
      return e.center + fraction * u * e.radii;
    }
  }
}

// The point of an ellipsoid's surface in direction `d` (normalised) from its centre.
dvec3 onSurface(const Ellipsoid& e, const dvec3& d, double fraction = 1.0) {
  return e.center + fraction * glm::normalize(d) * e.radii;
}

}  // namespace

void addFibres(const Frame& f, const Anatomy& anatomy, Rng& rng, ChannelScene& channel) {
  Grower grower(f, anatomy.envelope, rng, channel);
  const double k = f.scale;
  // Fibres cannot be thinner than a voxel, so small stacks get fewer of
  // them to stay sparse.
  const double share = std::clamp(2.0 * k, 0.3, 1.0);
  auto count = [share](int n) { return std::max(1, static_cast<int>(std::lround(n * share))); };
  const double jitter = 4.0 * k;  // spread of axons within a nerve or tract, µm
  auto near = [&](const dvec3& p) { return p + jitter * randomUnit(rng); };

  Style axon{.radius = 0.45 * k, .intensity = 380, .steer = 0.45, .wiggle = 0.25};
  Style terminal{.radius = 0.4 * k, .intensity = 380, .wiggle = 0.4, .boutons = 0.12};
  for (int eye = 0; eye < 2; ++eye) {
    const int target = 1 - eye;  // retinal axons cross to the other side
    const double medial = eye == 0 ? 1.0 : -1.0;
    const Ellipsoid& e = anatomy.eye[eye];
    const Ellipsoid& np = anatomy.neuropil[target];
    terminal.confine = &np;
    const dvec3 nerveHead = onSurface(e, dvec3(0.35, medial, 0.25), 0.9);
    const dvec3 entry = onSurface(np, dvec3(-0.9, 0.0, 0.35), 0.9);
    for (int i = 0, n = count(22); i < n; ++i) {
      // Ganglion cells lie all over the retina's innermost layer.
      const dvec3 soma = onSurface(e, randomUnit(rng) + dvec3(0.2, 0.4 * medial, 0.0), 0.55);
      Tip tip = grower.start(soma, nerveHead, axon);
      tip.intensity *= static_cast<float>(rng.uniform(0.6, 1.0));
      tip = grower.follow(tip, {near(nerveHead), near(anatomy.chiasm), near(entry)}, axon);
      tip = grower.follow(tip, {pointIn(rng, np, 0.8)}, axon);
      grower.arbor(tip, 10.0 * k, 3, terminal);
    }
  }

  // Tectal neurons: bright cell bodies beside the neuropil, dendrites into
  // it, and about half with an axon to the hindbrain (tectobulbar tract).
  Style dendrite{.radius = 0.6 * k,
                 .intensity = 300,
                 .steer = 0.3,
                 .wiggle = 0.35,
                 .boutons = 0.05,
                 .branching = 0.08,
                 .depth = 1};
  Style descending{.radius = 0.5 * k,
                   .intensity = 300,
                   .steer = 0.4,
                   .wiggle = 0.2,
                   .branching = 0.02,
                   .depth = 1};
  for (int i = 0, n = count(36); i < n; ++i) {
    const int side = i % 2;
    const double lateral = side == 0 ? -1.0 : 1.0;
    const Ellipsoid& np = anatomy.neuropil[side];
    dvec3 soma{0.0};
    bool found = false;
    for (int attempt = 0; attempt < 200 && !found; ++attempt) {
      soma = pointIn(rng, anatomy.tectum[side]);
      const double d2 = np.distance2(soma);
      found = d2 > 1.2 && d2 < 2.5;
    }
    if (!found) {
      continue;
    }
    const double r = std::max(2.6 * k, 1.5 * f.lateral);
    const float brightness = static_cast<float>(rng.uniform(0.7, 1.0));
    channel.blobs.push_back(makeBlob(f, soma, dvec3(r), randomRotation(rng), 230 * brightness, 0.1f,
                                     static_cast<std::uint32_t>(i)));
    Style d = dendrite;
    d.confine = &np;
    const int primaries = 2 + static_cast<int>(rng.below(2));
    for (int j = 0; j < primaries; ++j) {
      Tip tip = grower.start(soma, pointIn(rng, np, 0.7), d);
      tip = grower.grow(tip, pointIn(rng, np, 0.7), 25.0 * k, d);
      grower.arbor(tip, 6.0 * k, 2, terminal);
    }
    if (rng.chance(0.5)) {
      Tip tip = grower.start(soma, f.at(0.62, 0.5 + lateral * 0.1, 0.6), descending);
      grower.follow(tip,
                    {near(f.at(0.62, 0.5 + lateral * 0.1, 0.6)),
                     near(f.at(0.93, 0.5 + lateral * 0.07, 0.62))},
                    descending);
    }
  }

  // Longitudinal tracts along the hindbrain, and a pair of thick axons that
  // cross the midline and descend on the other side.
  Style tract{.radius = 0.6 * k, .intensity = 300, .steer = 0.5, .wiggle = 0.15};
  Style giant{.radius = 1.4 * k, .intensity = 260, .steer = 0.5, .wiggle = 0.1};
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? -1.0 : 1.0;
    for (int i = 0, n = count(3); i < n; ++i) {
      const dvec3 from = near(f.at(0.32, 0.5 + s * 0.04, 0.55));
      grower.follow(grower.start(from, f.at(0.6, 0.5, 0.58), tract),
                    {near(f.at(0.6, 0.5 + s * 0.035, 0.58)), near(f.at(0.95, 0.5 + s * 0.04, 0.6))},
                    tract);
    }
    const dvec3 body = f.at(0.72, 0.5 + s * 0.07, 0.5);
    channel.blobs.push_back(makeBlob(f, body, dvec3(std::max(4.0 * k, 2.0 * f.lateral)),
                                     glm::dmat3(1.0), 230, 0.1f,
                                     100u + static_cast<unsigned>(side)));
    grower.follow(
        grower.start(body, f.at(0.74, 0.5, 0.56), giant),
        {f.at(0.74, 0.5, 0.56), f.at(0.8, 0.5 - s * 0.03, 0.58), f.at(0.95, 0.5 - s * 0.03, 0.6)},
        giant);
  }
  addRegion(f, channel, anatomy.envelope, 4.0f);
}

void addMuscle(const Frame& f, const Anatomy& anatomy, Rng& rng, ChannelScene& channel) {
  struct Bundle {
    double u, v, w, angle, length;  // centre (fractions), degrees in xy, fraction of x extent
    int across, deep;               // fibres side by side and stacked in z
  };
  // Paired jaw and gill muscles of the left side (mirrored to the right)
  // and one on the midline, all ventral. Mostly along the body axis, like
  // the hyoid and mandibular muscles in a dorsal view.
  const Bundle left[] = {
      {0.30, 0.40, 0.78, 14.0, 0.26, 3, 3},
      {0.50, 0.26, 0.74, -16.0, 0.30, 4, 2},
      {0.72, 0.36, 0.78, 6.0, 0.34, 3, 3},
  };
  std::vector<Bundle> bundles;
  for (const Bundle& b : left) {
    bundles.push_back(b);
    bundles.push_back({b.u, 1.0 - b.v, b.w, -b.angle, b.length, b.across, b.deep});
  }
  bundles.push_back({0.60, 0.5, 0.86, 0.0, 0.36, 4, 2});

  const double radius = std::max(2.8 * f.scale, 1.5 * f.lateral);
  // Sarcomeres are about 2.4 µm; at least 5 voxels so the blur keeps them.
  const double period = std::max(2.4 * f.scale, 5.0 * f.lateral);
  const double segment = std::max(2.0 * radius, 2.0 * f.lateral);
  for (const Bundle& b : bundles) {
    const double angle = b.angle * std::numbers::pi / 180.0;
    const dvec3 centre = f.at(b.u, b.v, b.w);
    const dvec3 dir = glm::normalize(dvec3(std::cos(angle), std::sin(angle), 0.04 * rng.normal()));
    const dvec3 side = glm::normalize(glm::cross(dir, dvec3(0, 0, 1)));
    const dvec3 up = glm::cross(side, dir);
    for (int j = 0; j < b.deep; ++j) {
      for (int i = 0; i < b.across; ++i) {
        // Hexagonal packing: alternate layers shift by half a fibre.
        const double across = (i - 0.5 * (b.across - 1) + 0.5 * (j % 2)) * 2.3 * radius;
        const double deep = (j - 0.5 * (b.deep - 1)) * 2.1 * radius;
        const dvec3 origin = centre + side * across + up * deep + 0.15 * radius * randomUnit(rng);
        const double r = radius * (1.0 + 0.1 * rng.normal());
        const float bright = static_cast<float>(320.0 * rng.uniform(0.7, 1.0));
        const double length = b.length * f.extent.x * rng.uniform(0.8, 1.0);
        const double begin = -0.5 * length + rng.uniform(-0.08, 0.08) * length;
        const dvec3 axis = glm::normalize(dir + 0.025 * randomUnit(rng));
        const int n = std::max(2, static_cast<int>(std::ceil(length / segment)));
        auto phaseAt = [&](const dvec3& p) { return glm::dot(p - centre, dir) / period; };
        double wobble = 0.0;
        dvec3 a = origin + axis * begin;
        for (int s = 0; s < n; ++s) {
          wobble = std::clamp(wobble + 0.04 * radius * rng.normal(), -0.25 * radius, 0.25 * radius);
          const dvec3 e = origin + axis * (begin + (s + 1) * length / n) + side * wobble;
          // Fibres taper and dim towards their tendons.
          const double t = (s + 0.5) / n;
          const double taper = std::min(1.0, 5.0 * std::min(t, 1.0 - t));
          channel.tubes.push_back(makeTube(f, a, e, r * (0.45 + 0.55 * taper),
                                           bright * static_cast<float>(0.55 + 0.45 * taper),
                                           phaseAt(a), phaseAt(e) - phaseAt(a)));
          a = e;
        }
      }
    }
  }
  addRegion(f, channel, anatomy.envelope, 6.0f);
}

}  // namespace fluxel::sample
