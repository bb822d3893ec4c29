// Test library: a shared library that is not a driftflow plugin.
#include <boost/config.hpp>

extern "C" BOOST_SYMBOL_EXPORT int some_other_function() { return 42; }
