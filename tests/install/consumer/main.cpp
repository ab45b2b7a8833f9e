// One ART-VS servo step on two simulated views, against the installed package.
#include <artvs/artvs.h>

#include <cstdio>

int main() {
  const artvs::PosterScene scene = artvs::loadPosterScene();  // the default poster (visp-images-data)
  const artvs::CameraIntrinsics camera = artvs::simulationCamera();
  const artvs::Renderer renderer(scene, camera);
  artvs::Pose near = artvs::desiredCameraPose();
  near.translation() += Eigen::Vector3d(0.02, -0.01, 0.03);
  const artvs::RenderedFrame goal = renderer.render(artvs::desiredCameraPose()), now = renderer.render(near);

  artvs::MethodConfig config;  // every field is a preset key (configs/*.yaml)
  config.method = "artvs";
  config.backbone = "builtin";  // or a Hugging Face checkpoint folder
  const auto method = artvs::makeMethod(config);
  method->setDesired({goal.image, goal.depth, std::nullopt}, /*seed=*/0);
  const artvs::MethodStep step = method->match({now.image, now.depth, std::nullopt});

  artvs::IbvsController control(camera);
  const artvs::IbvsOutput out = control.update(step.matches, now.depth);
  const artvs::Twist& v = out.command;  // camera frame: vx vy vz wx wy wz
  std::printf("artvs %s, %s phase: %zu matches, rank %d, twist %.4f %.4f %.4f %.4f %.4f %.4f\n", ARTVS_VERSION,
              artvs::phaseName(step.phase), step.matches.size(), out.rank, v[0], v[1], v[2], v[3], v[4], v[5]);
  return out.valid ? 0 : 1;
}
