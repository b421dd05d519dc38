#pragma once
// `longstream run --dataset META_ROOT --output OUT_ROOT [--shard i/n] [--devices ...]
// [run options]`: every sequence of a dataset, each as one `longstream run` child process
// writing OUT_ROOT/<seq>/. `longstream run` hands over to it when --dataset is given.
namespace longstream::cli {

int run_dataset(int argc, char** argv);

}  // namespace longstream::cli
