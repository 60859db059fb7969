// `ogskel skeletonize --server` against a real ogskel-server: every option,
// the origin and the point limit cross the wire, and remote files equal
// local ones byte for byte.
#include <cstdio>
#include <string>

#include "cli_fixture.h"
#include "georef_cloud.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "support/server_process.h"

namespace ogskel::cli {
namespace {

using ::testing::HasSubstr;
using testing_support::ServerProcess;

class RemoteCli : public Cli {
 protected:
  // Starts a server with `flags`; false when it did not start.
  bool StartServer(std::vector<std::string> flags = {}) {
    flags.push_back("--workers=2");
    server_ = std::make_unique<ServerProcess>(std::move(flags));
    if (!server_->WaitStarted()) return false;
    address_ = "127.0.0.1:" + std::to_string(server_->port());
    return true;
  }
  std::unique_ptr<ServerProcess> server_;
  std::string address_;
};

TEST_F(RemoteCli, NonDefaultOptionsGiveTheLocalResult) {
  ASSERT_TRUE(StartServer());
  ASSERT_EQ(Run("generate tree -o tree.ply --points 20000 --noise 0.02 --quiet").code, 0);
  const std::string flags =
      " --sampling-max-working-points 5000 --neighbors-spacing-neighbors 6 --neighbors-edge-radius 1.3 "
      "--neighbors-stray-factor 4 --neighbors-local-stray-factor 2.5 --reeb-slab-width 4 --reeb-slab-phase 0.4 "
      "--reeb-gap-fill-straightness 0.8 "
      "--reeb-min-component-fraction 0.05 --kisses-pinch-ratio 0.25 --kisses-half-ratio 0.1 "
      "--kisses-max-chain 6 --loops-min-width 3 --loops-inside-winding 0.4 --loops-coherence-residual 0.2 "
      "--bridges-max-gap 8 --spurs-min-slabs 1.5 --spurs-min-reach 0.7 --embedding-boundary-nodes=false "
      "--embedding-medial-nodes=false --quiet";
  ASSERT_EQ(Run("skeletonize tree.ply -o local.json --labels local.labels" + flags).code, 0);
  const testing_support::CliResult r =
      Run("skeletonize tree.ply -o remote.json --labels remote.labels --server " + address_ + flags);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Read("remote.json"), Read("local.json"));
  EXPECT_EQ(Read("remote.labels"), Read("local.labels"));
  ASSERT_EQ(Run("skeletonize tree.ply -o default.json --quiet --server " + address_).code, 0);
  EXPECT_NE(Read("default.json"), Read("remote.json"));
  // Out of range: refused before anything is sent, naming the flag.
  EXPECT_EQ(Run("skeletonize tree.ply --reeb-slab-width 500 --server " + address_).code, 2);
  // The paper's options too.
  const std::string paper = " --raw --octree-max-points-per-leaf 60 --octree-max-depth 12 "
                            "--octree-graph-degenerate-floor 0.2 --quiet";
  ASSERT_EQ(Run("skeletonize tree.ply -o local_raw.json" + paper).code, 0);
  ASSERT_EQ(Run("skeletonize tree.ply -o remote_raw.json --server " + address_ + paper).code, 0);
  EXPECT_EQ(Read("remote_raw.json"), Read("local_raw.json"));
}

TEST_F(RemoteCli, GeoreferencedCloudThroughTheServer) {
  ASSERT_TRUE(StartServer());
  Write("utm.xyz", GeorefXyz(kUtmShift));
  Write("at0.xyz", GeorefXyz({0, 0, 0}));
  ASSERT_EQ(Run("skeletonize utm.xyz -o local.json --quiet").code, 0);
  const testing_support::CliResult r =
      Run("skeletonize utm.xyz at0.xyz -o remote --jobs 2 --quiet --server " + address_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Read("remote/utm.skeleton.json"), Read("local.json"));
  ASSERT_EQ(Run("skeletonize at0.xyz -o at0.json --quiet").code, 0);
  EXPECT_EQ(Read("remote/at0.skeleton.json"), Read("at0.json"));
}

TEST_F(RemoteCli, TheServersPointLimitIsCheckedBeforeTheFileIsRead) {
  ASSERT_TRUE(StartServer({"--max-points=500"}));
  ASSERT_EQ(Run("generate tube -o tube.ply --points 1000 --quiet").code, 0);
  const testing_support::CliResult r = Run("skeletonize tube.ply --server " + address_);
  EXPECT_EQ(r.code, 1);
  // The CLI's own message from the header, not the server's refusal of the upload.
  EXPECT_THAT(r.err, HasSubstr("tube.ply: the file holds 1000 points, more than the limit of 500 "
                               "(--max-points, or the server's limit)"));
  EXPECT_EQ(server_->LogLines("job").size(), 0u) << "nothing should have been uploaded";
}

TEST(ServerHelp, ListsTheFlagsWithoutTheBuildPath) {
  std::string out;
  FILE* p = ::popen("'" OGSKEL_BIN_DIR "/ogskel-server' --help 2>&1", "r");
  ASSERT_NE(p, nullptr);
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof(buf), p)) > 0;) out.append(buf, n);
  ::pclose(p);
  EXPECT_THAT(out, HasSubstr("--max_points"));
  EXPECT_THAT(out, HasSubstr("Flags from ogskel-server:"));
  EXPECT_THAT(out, ::testing::Not(HasSubstr(OGSKEL_SOURCE_DIR)));
  EXPECT_THAT(out, ::testing::Not(HasSubstr("main.cpp")));
}

}  // namespace
}  // namespace ogskel::cli
