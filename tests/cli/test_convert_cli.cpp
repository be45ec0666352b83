// fluxel convert and sample --zarr, checked by other tools: Python's zarr
// reads every level, tifffile the source, numpy down-samples independently,
// and the NGFF 0.4 rules on the metadata are checked one by one.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

std::string fluxel(const std::string& args, int* status = nullptr) {
  std::string output;
  const int s = test::runCommand(
      test::shellQuote(test::fluxelBinary().string()) + " " + args + " 2>&1", &output);
  if (status)
    *status = s;
  return output;
}

// check.py SOURCE.tif STORE mean|mode: level 0 equals the TIFF (as (t,) c,
// z, y, x), each level equals numpy's own 2×2(×2) reduction of the one
// before (the last voxel of an odd axis repeated), and the metadata follow
// NGFF 0.4: version, axes (types, order, units), one scale per axis that
// never shrinks, paths that exist, omero channels.
const char* kCheck = R"(
import sys, numpy as np, tifffile, zarr
tif, store, how = sys.argv[1], sys.argv[2], sys.argv[3]
with tifffile.TiffFile(tif) as t:
    series = t.series[0]
    src, axes = series.asarray(), series.axes
order = [a for a in 'TCZYX' if a in axes]
src = np.transpose(src, [axes.index(a) for a in order])
if 'C' not in axes: src = np.expand_dims(src, order.index('Z'))
timed = 'T' in axes
g = zarr.open_group(store, mode='r')
ms = g.attrs['multiscales']
assert isinstance(ms, list) and ms[0]['version'] == '0.4'
ms = ms[0]
names = [a['name'] for a in ms['axes']]
types = [a.get('type') for a in ms['axes']]
assert names == (['t'] if timed else []) + ['c', 'z', 'y', 'x'], names
assert types == (['time'] if timed else []) + ['channel', 'space', 'space', 'space'], types
units = {a.get('unit') for a in ms['axes'] if a['type'] == 'space'}
assert units == {'micrometer'}, units
assert len(ms['datasets']) >= 2
def down(a, halve_z):
    z = a.ndim - 3
    for axis in ([z] if halve_z else []) + [z + 1, z + 2]:
        if a.shape[axis] % 2:
            a = np.concatenate([a, np.take(a, [-1], axis=axis)], axis=axis)
    lead = a.shape[:z]
    f = 2 if halve_z else 1
    v = a.reshape(lead + (a.shape[z] // f, f, a.shape[z + 1] // 2, 2, a.shape[z + 2] // 2, 2))
    n = len(lead)
    v = np.moveaxis(v, [n + 1, n + 3, n + 5], [-3, -2, -1])
    v = v.reshape(v.shape[:-3] + (-1,))
    if how == 'mean':
        return np.floor(v.astype(np.float64).mean(axis=-1) + 0.5).astype(a.dtype)
    s = np.sort(v, axis=-1)
    best = np.zeros(s.shape[:-1], a.dtype)
    count = np.zeros(s.shape[:-1], int)
    for i in range(s.shape[-1]):
        c = (s == s[..., i:i + 1]).sum(axis=-1)
        better = c > count
        best[better], count[better] = s[..., i][better], c[better]
    return best
prev = prev_scale = None
for i, d in enumerate(ms['datasets']):
    ct = d['coordinateTransformations']
    assert ct[0]['type'] == 'scale' and len(ct[0]['scale']) == len(names)
    scale = ct[0]['scale']
    a = g[d['path']]
    data = a[...]
    if i == 0:
        assert data.shape == src.shape and data.dtype == src.dtype, (data.shape, src.shape)
        assert np.array_equal(data, src), 'level 0 is not the source'
    else:
        assert all(s >= p for s, p in zip(scale, prev_scale)), 'a scale shrinks'
        halve_z = data.shape[-3] != prev.shape[-3]
        want = down(prev, halve_z)
        assert data.shape == want.shape, (data.shape, want.shape)
        assert np.array_equal(data, want), 'level %d is not the level before halved' % i
    prev, prev_scale = data, scale
channels = g.attrs['omero']['channels']
assert len(channels) == src.shape[-4]
for c in channels:
    assert len(c['color']) == 6 and int(c['color'], 16) >= 0
    assert c['window']['start'] <= c['window']['end']
print('ok', len(ms['datasets']), src.shape, a.compressor.codec_id)
)";

std::string check(const fs::path& dir, const fs::path& tif, const fs::path& store,
                  const std::string& how) {
  const fs::path script = dir / "check.py";
  std::ofstream(script) << kCheck;
  std::string seen;
  test::runCommand(test::python() + " " + test::shellQuote(script.string()) + " " +
                       test::shellQuote(tif.string()) + " " + test::shellQuote(store.string()) +
                       " " + how + " 2>&1",
                   &seen);
  return seen;
}

TEST(ConvertCli, ATiffBecomesAPyramidThatZarrReadsLevelByLevel) {
  const auto dir = test::scratchDir("cli-convert");
  const fs::path tif = dir / "s.tif", store = dir / "s.ome.zarr";
  fs::remove_all(store);
  int status = -1;
  std::string out =
      fluxel("sample " + test::shellQuote(tif.string()) + " --size 91,70,23 --channels 2 --bits 16",
             &status);
  ASSERT_EQ(status, 0) << out;
  out = fluxel("convert " + test::shellQuote(tif.string()) + " -o " +
                   test::shellQuote(store.string()) + " --chunks 8,32,24 --levels 4",
               &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("4 levels (91×70×23 to 12×9×12)"), std::string::npos) << out;
  EXPECT_EQ(check(dir, tif, store, "mean"), "ok 4 (2, 23, 70, 91) zstd\n");

  // The store exists: refused unless replaced.
  out = fluxel(
      "convert " + test::shellQuote(tif.string()) + " -o " + test::shellQuote(store.string()),
      &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("already exists (--overwrite replaces it)"), std::string::npos) << out;
  out = fluxel("convert " + test::shellQuote(tif.string()) + " -o " +
                   test::shellQuote(store.string()) +
                   " --overwrite --compression blosc --downsample mode --levels 3",
               &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_EQ(check(dir, tif, store, "mode"), "ok 3 (2, 23, 70, 91) blosc\n");
}

TEST(ConvertCli, ATimeSeriesKeepsItsTimeAxis) {
  const auto dir = test::scratchDir("cli-convert-time");
  const fs::path tif = dir / "t.tif", store = dir / "t.ome.zarr";
  fs::remove_all(store);
  const fs::path make = dir / "make.py";
  std::ofstream(make) << "import sys, numpy as np, tifffile\n"
                         "rng = np.random.default_rng(3)\n"
                         "d = rng.integers(0, 255, (3, 9, 2, 20, 17), dtype=np.uint8)\n"
                         "tifffile.imwrite(sys.argv[1], d, imagej=True, metadata={'axes': "
                         "'TZCYX', 'spacing': 1.0, 'unit': 'micron'}, resolution=(1.0, 1.0))\n";
  ASSERT_EQ(test::runCommand(test::python() + " " + test::shellQuote(make.string()) + " " +
                             test::shellQuote(tif.string())),
            0);
  int status = -1;
  const std::string out = fluxel("convert " + test::shellQuote(tif.string()) + " -o " +
                                     test::shellQuote(store.string()) + " --chunks 4,8,8",
                                 &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("2 channels × 3 time points"), std::string::npos) << out;
  EXPECT_EQ(check(dir, tif, store, "mean"), "ok 3 (3, 2, 9, 20, 17) zstd\n");
}

// The sample drawn into a pyramid slab by slab is the sample written whole.
TEST(ConvertCli, SampleWritesItsPyramidDirectly) {
  const auto dir = test::scratchDir("cli-sample-zarr");
  const fs::path tif = dir / "s.tif", store = dir / "s.ome.zarr";
  fs::remove_all(store);
  int status = -1;
  std::string out =
      fluxel("sample " + test::shellQuote(tif.string()) + " --size 130,64,40 --channels 3 --seed 4",
             &status);
  ASSERT_EQ(status, 0) << out;
  out = fluxel("sample --zarr " + test::shellQuote(store.string()) +
                   " --size 130,64,40 --channels 3 --seed 4 --chunks 16",
               &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_EQ(check(dir, tif, store, "mean"), "ok 5 (3, 40, 64, 130) zstd\n");
  out = fluxel("info " + test::shellQuote(store.string()), &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("channels  3: [Fibres]"), std::string::npos) << out;
  EXPECT_NE(out.find("levels    5: 130×64×40 65×32×40 33×16×40 17×8×20 9×4×10"), std::string::npos)
      << out;

  // A pyramid's level read slab by slab into a pyramid of its own.
  const fs::path again = dir / "level1.ome.zarr";
  fs::remove_all(again);
  out = fluxel("convert " + test::shellQuote(store.string()) + " --level 1 -o " +
                   test::shellQuote(again.string()) + " --chunks 6,16,16",
               &status);
  ASSERT_EQ(status, 0) << out;
  const fs::path same = dir / "same.py";
  std::ofstream(same) << "import sys, numpy as np, zarr\n"
                         "a = zarr.open_group(sys.argv[1], mode='r')['1'][...]\n"
                         "b = zarr.open_group(sys.argv[2], mode='r')['0'][...]\n"
                         "print(a.shape, np.array_equal(a, b))\n";
  std::string seen;
  test::runCommand(test::python() + " " + test::shellQuote(same.string()) + " " +
                       test::shellQuote(store.string()) + " " + test::shellQuote(again.string()),
                   &seen);
  EXPECT_EQ(seen, "(3, 40, 32, 65) True\n");
}

TEST(ConvertCli, BadInputIsNamedAndLeavesNoStore) {
  const auto dir = test::scratchDir("cli-convert-bad");
  const fs::path bad = dir / "bad.tif", store = dir / "bad.ome.zarr";
  std::ofstream(bad) << "II*\0 not really a TIFF";
  fs::remove_all(store);
  int status = -1;
  const std::string out = fluxel(
      "convert " + test::shellQuote(bad.string()) + " -o " + test::shellQuote(store.string()),
      &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("bad.tif"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(store));
  EXPECT_FALSE(fs::exists(dir / "bad.ome.zarr.partial"));
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel
