#include "graph/dtype.hpp"
