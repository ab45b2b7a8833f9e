// The tabletop scenes of the grasping trials: deterministic from the seed, instances fixed across scenes and
// distinct within a category, no overlapping objects, grasp primitives that bound their meshes, the four
// backgrounds, and a render in which the target is where the scene put it.
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/simulation/mesh_renderer.h"
#include "artvs/simulation/scene.h"
#include "artvs/simulation/tabletop_scene.h"

using namespace artvs;

namespace {

bool sameMesh(const TexturedMesh& a, const TexturedMesh& b) {
  if (a.vertices.size() != b.vertices.size()) return false;
  for (size_t i = 0; i < a.vertices.size(); ++i)
    if (a.vertices[i] != b.vertices[i]) return false;
  return true;
}

}  // namespace

TEST(TabletopScene, SameSeedSameSceneAndTheReferenceInstanceIsFixed) {
  const TabletopScene a = makeTabletopScene(3), b = makeTabletopScene(3), c = makeTabletopScene(4);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (size_t i = 0; i < a.objects.size(); ++i) EXPECT_TRUE(sameMesh(a.objects[i].mesh, b.objects[i].mesh)) << i;
  EXPECT_EQ(cv::norm(a.table.texture, b.table.texture, cv::NORM_INF), 0.0);
  EXPECT_FALSE(sameMesh(a.objects[0].mesh, c.objects[0].mesh));  // placed elsewhere
  // The reference bottle is one object: the same shape in every scene, wherever it lies.
  EXPECT_EQ(a.objects[0].grasp.radius, c.objects[0].grasp.radius);
  EXPECT_EQ(a.objects[0].grasp.length, c.objects[0].grasp.length);
  EXPECT_EQ(a.objects[0].instance, 0);
}

TEST(TabletopScene, InstancesOfACategoryDiffer) {
  const cv::Mat labels(300, 400, CV_8UC3, cv::Scalar(10, 200, 30));
  std::vector<TabletopObject> bottles, boxes;
  for (int i = 0; i < 6; ++i) {
    bottles.push_back(makeTabletopObject(ObjectCategory::Bottle, i, Pose::Identity(), labels));
    boxes.push_back(makeTabletopObject(ObjectCategory::Box, i, Pose::Identity(), labels));
  }
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j) {
      EXPECT_GT(std::abs(bottles[i].grasp.length - bottles[j].grasp.length) +
                    std::abs(bottles[i].grasp.radius - bottles[j].grasp.radius),
                1e-3)
          << i << " " << j;
      EXPECT_GT((boxes[i].grasp.size - boxes[j].grasp.size).norm(), 1e-3) << i << " " << j;
    }
  // The glossy bottle has no texture and a strong highlight; the others carry a label.
  EXPECT_TRUE(bottles[5].mesh.texture.empty());
  EXPECT_GT(bottles[5].mesh.specular, 0.5f);
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(bottles[i].mesh.texture.empty());
  // Every box fits the 85 mm stroke across its width; every bottle too.
  for (const auto& o : boxes) EXPECT_LT(o.grasp.size.y(), 0.085);
  for (const auto& o : bottles) EXPECT_LT(2 * o.grasp.radius, 0.085);
  EXPECT_THROW(makeTabletopObject(ObjectCategory::Box, 6, Pose::Identity(), labels), Error);
  EXPECT_THROW(makeTabletopObject(ObjectCategory::Box, 0, Pose::Identity(), cv::Mat()), Error);
}

TEST(TabletopScene, ObjectsDoNotOverlapAndTheirPrimitivesBoundTheirMeshes) {
  for (uint64_t seed = 0; seed < 4; ++seed) {
    TabletopParams params;
    params.category = seed % 2 ? ObjectCategory::Box : ObjectCategory::Bottle;
    params.distractors = 5;
    const TabletopScene s = makeTabletopScene(seed, params);
    EXPECT_GE(s.objects.size(), 4u) << seed;
    EXPECT_EQ(s.objects[0].category, params.category);
    for (size_t i = 0; i < s.objects.size(); ++i) {
      const TabletopObject& o = s.objects[i];
      EXPECT_EQ(o.mesh.object_id, i + 2);
      // Inflated by 1 mm (the facets of the 96-sided revolution lie inside its circle), every vertex is inside.
      GraspObject inflated = o.grasp;
      inflated.radius += 0.001;
      inflated.length += 0.002;
      inflated.size += Eigen::Vector3d::Constant(0.002);
      inflated.wMo.translation().z() -= 0.001;
      for (const auto& v : o.mesh.vertices) ASSERT_TRUE(inflated.contains(v.cast<double>())) << seed << " " << i;
      // Nothing of another object is inside its primitive.
      for (size_t j = 0; j < s.objects.size(); ++j) {
        if (j == i) continue;
        for (const auto& v : s.objects[j].mesh.vertices) ASSERT_FALSE(o.grasp.contains(v.cast<double>()));
      }
    }
  }
}

TEST(TabletopScene, TheFourBackgroundsLookTheirPart) {
  auto stats = [](const cv::Mat& t) {
    cv::Mat grey, gx;
    cv::cvtColor(t, grey, cv::COLOR_BGR2GRAY);
    cv::Sobel(grey, gx, CV_32F, 1, 0);
    return std::make_pair(cv::mean(t), cv::mean(cv::abs(gx))[0]);
  };
  const auto [wood, wood_edges] = stats(tableTexture(TableBackground::Wood, 1, {512, 384}));
  const auto [foil, foil_edges] = stats(tableTexture(TableBackground::Foil, 1, {512, 384}));
  const auto [kraft, kraft_edges] = stats(tableTexture(TableBackground::Kraft, 1, {512, 384}));
  const auto [towel, towel_edges] = stats(tableTexture(TableBackground::Towel, 1, {512, 384}));
  EXPECT_GT(wood[2], wood[0] + 30);  // brown: red over blue
  EXPECT_GT(kraft[2], kraft[0] + 30);
  EXPECT_LT(std::abs(foil[2] - foil[0]), 10);  // grey
  EXPECT_GT(towel[2], towel[0] + 30);          // red check
  EXPECT_GT(foil_edges, 1.5 * kraft_edges);    // crumpled foil is the busiest surface
  EXPECT_NE(
      cv::norm(tableTexture(TableBackground::Kraft, 1, {64, 48}), tableTexture(TableBackground::Kraft, 2, {64, 48})),
      0.0);
  EXPECT_EQ(parseBackground("towel"), TableBackground::Towel);
  EXPECT_THROW(parseBackground("marble"), Error);
  EXPECT_EQ(parseCategory("box"), ObjectCategory::Box);
  EXPECT_THROW(parseCategory("shoe"), Error);
}

TEST(TabletopScene, RenderedFromAboveTheTargetIsAtTheCentre) {
  const TabletopScene s = makeTabletopScene(7);
  const MeshRenderer renderer(sceneMeshes(s), simulationCamera(), {128, 128, 128}, s.lighting);
  RenderedFrame f;
  renderer.render(desiredCameraPose(), f);
  const cv::Point2i centre(720, 540);
  int target = 0, seen = 0;
  for (int dy = -5; dy <= 5; ++dy)
    for (int dx = -5; dx <= 5; ++dx) {
      ++seen;
      target += f.mask.at<uint16_t>(centre.y + dy, centre.x + dx) == 2;
    }
  EXPECT_GT(target, seen / 2) << "the target (within 3 cm of the table centre) under the camera";
  // Depth: the table at 0.61 m where it shows, the target nearer.
  EXPECT_LT(f.depth.at<float>(centre.y, centre.x), 0.61f);
  cv::Mat table_mask = f.mask == 1;
  EXPECT_GT(cv::countNonZero(table_mask), f.mask.total() / 3);
  // Moving the distractors keeps the target and changes the others.
  const TabletopScene moved = moveDistractors(s, 99);
  EXPECT_TRUE(sameMesh(moved.objects[0].mesh, s.objects[0].mesh));
  ASSERT_GT(moved.objects.size(), 1u);
  EXPECT_FALSE(sameMesh(moved.objects[1].mesh, s.objects[1].mesh));
  // A lighting change is mild: intensity within 15 %, direction within 15 degrees.
  const MeshLighting l = varyLighting(s.lighting, 5);
  EXPECT_NEAR(l.intensity, s.lighting.intensity, 0.15 * s.lighting.intensity + 1e-12);
  EXPECT_LE(std::acos(l.towards_light.normalized().dot(s.lighting.towards_light.normalized())),
            15.0 * M_PI / 180 + 1e-9);
}
