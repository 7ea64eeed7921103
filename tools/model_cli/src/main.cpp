#include "repetita/model_cli/model_cli.hpp"

int main(int argc, char** argv) { return repetita::model_cli::run(argc, argv); }
