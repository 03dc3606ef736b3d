// A shared library without the plug-in entry points.
extern "C" __attribute__((visibility("default"))) int some_other_function() { return 1; }
