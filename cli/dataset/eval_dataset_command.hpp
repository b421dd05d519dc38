#pragma once
// `longstream eval --dataset META_ROOT --pred OUTPUT_ROOT ...` (the official eval.py over
// a whole dataset). `longstream eval` hands over to it when --dataset is given.
namespace longstream::cli {

int run_eval_dataset(int argc, char** argv);

}  // namespace longstream::cli
