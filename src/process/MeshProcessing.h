#pragma once

#include <cstddef>

#include "core/Mesh.h"
#include "process/Task.h"

namespace fluxel {

// Measures of a triangle mesh, in its units.
double meshArea(const TriangleMesh& mesh);
// The volume a closed mesh encloses (divergence theorem): positive when its
// triangles are counter-clockwise seen from outside.
double meshVolume(const TriangleMesh& mesh);
// V - E + F over the vertices the triangles use and their distinct edges:
// 2 for each closed surface of genus 0.
long eulerCharacteristic(const TriangleMesh& mesh);

struct SmoothOptions {
  std::size_t iterations = 10;
  // Taubin's two steps per iteration: towards the neighbours' mean by
  // lambda, then back by mu (|mu| > lambda), which keeps the surface's size
  // where plain Laplacian smoothing shrinks it.
  double lambda = 0.5;
  double mu = -0.53;
  unsigned threads = 0;  // 0 = all cores
};

// Taubin λ|μ smoothing with uniform weights over each vertex's neighbours
// (the vertices it shares an edge with); vertices of no triangle stay.
// Triangles are kept; normals are recomputed from the faces. Reports
// progress, throws Cancelled.
void smoothMesh(TriangleMesh& mesh, const SmoothOptions& options, TaskSpan task = {});

struct DecimateOptions {
  // The fraction of the triangles to keep, in (0, 1].
  double keep = 0.5;
};

// Quadric edge collapse (each vertex's error quadric from its triangles'
// planes, weighted by area; the cheapest edge first, its vertices merged at
// the point of least error). A collapse is made only when it keeps the
// surface manifold and watertight: the edge is shared by exactly two
// triangles, the two vertices have no neighbours in common but the two
// opposite corners (the link condition), no vertex is left with fewer than
// three neighbours, and no remaining triangle turns over or becomes
// degenerate. Edges on a border of the mesh, or shared by more than two
// triangles, and their vertices, are kept. Stops at the target or when no
// edge may collapse; unused vertices are removed and normals recomputed from
// the faces. Reports progress, throws Cancelled.
void decimateMesh(TriangleMesh& mesh, const DecimateOptions& options, TaskSpan task = {});

}  // namespace fluxel
