// avateer-train: Active Shape Model training, and datasets.
//   avateer-train --out MODEL [--template MANIFEST_OR_MESH] [--flip] [--seed N] [--report FILE.json] DATA...
//       DATA: folders of images with .pts / .avateer.json, dlib XML, or .dataset.json manifests
//   avateer-train dataset --ibug DIR --out NAME.dataset.json [--test-fraction F] [--seed S]
//   avateer-train align DATASET.dataset.json      generalised Procrustes over the dataset's shapes
#include <CLI/CLI.hpp>

#include <iostream>

#include "avateer/data_schema/ibug_pts.h"
#include "avateer/trainer/import_ibug.h"
#include "avateer/trainer/procrustes.h"
#include "train_model.h"

namespace fs = std::filesystem;
using namespace avateer;

int main(int argc, char** argv) {
  CLI::App app{"avateer-train: build datasets and train Active Shape Models"};
  app.require_subcommand(0, 1);
  apps::TrainCommand train;
  app.add_option("--out", train.out, "The model file to write (training)");
  app.add_option(
      "--template", train.template_path,
      "Train a dense model of this template (manifest or mesh, or \"default\" for the embedded one); 68-point .pts are densified by its fit");
  app.add_option("--mesh", train.mesh, "With --template: the manifest's mesh, when it is not where the manifest says");
  app.add_option("--report", train.report, "Write a JSON report of the training");
  apps::add_training_options(app, train.settings);
  app.add_option("data", train.data, "Folders of images with .pts / .avateer.json, dlib XML files, or .dataset.json manifests");
  std::string ibug, out, dataset_path;
  trainer::ImportOptions opts;
  auto* ds = app.add_subcommand("dataset", "Make a dataset manifest from a folder of images with iBUG .pts files");
  ds->add_option("--ibug", ibug, "Folder of images with .pts beside them (searched recursively)")->required();
  ds->add_option("--out", out, "The dataset manifest to write (NAME.dataset.json)")->required();
  ds->add_option("--name", opts.name, "Dataset name");
  ds->add_option("--test-fraction", opts.test_fraction, "Share of groups (clips or photos) in the test split")->check(CLI::Range(0.0, 1.0));
  ds->add_option("--seed", opts.seed, "Seed of the split's shuffle");
  auto* al = app.add_subcommand("align", "Generalised Procrustes analysis of a dataset's shapes; prints the residual");
  al->add_option("dataset", dataset_path, "A .dataset.json")->required();
  CLI11_PARSE(app, argc, argv);

  if (!*ds && !*al) {
    if (train.out.empty() || train.data.empty()) {
      std::cerr << "avateer-train: training needs --out MODEL and at least one DATA folder or file (see --help)\n";
      return 2;
    }
    return apps::run_train(train);
  }

  if (*ds) {
    const fs::path out_path(out);
    const fs::path dir = out_path.has_parent_path() ? out_path.parent_path() : fs::path(".");
    auto d = trainer::import_ibug_folder(ibug, dir, opts);
    if (!d) {
      std::cerr << d.error().message() << "\n";
      return 1;
    }
    if (Status s = schema::write_dataset(out_path, *d); !s) {
      std::cerr << s.error().message() << "\n";
      return 1;
    }
    std::cout << "wrote " << out << ": " << d->items.size() << " images in " << d->split.size() << " groups, "
              << d->items_in(schema::Split::kTrain).size() << " train / " << d->items_in(schema::Split::kTest).size() << " test\n";
    return 0;
  }
  auto d = schema::read_dataset(dataset_path);
  if (!d) {
    std::cerr << d.error().message() << "\n";
    return 1;
  }
  const fs::path dir = fs::path(dataset_path).parent_path();
  std::vector<Eigen::MatrixX2d> shapes;
  for (const auto& it : d->items) {
    if (fs::path(it.annotation).extension() != ".pts") {
      std::cerr << it.annotation << ": align reads .pts annotations only for now\n";
      return 1;
    }
    auto p = schema::read_pts(dir / it.annotation);
    if (!p) {
      std::cerr << p.error().message() << "\n";
      return 1;
    }
    shapes.push_back(*p);
  }
  auto g = trainer::align_shapes(shapes);
  if (!g) {
    std::cerr << g.error().message() << "\n";
    return 1;
  }
  std::cout << "aligned " << shapes.size() << " shapes of " << g->mean.rows() << " points in " << g->iterations << " iterations; RMS residual "
            << g->rms_residual << " (units of the mean's RMS radius)\n";
  return 0;
}
