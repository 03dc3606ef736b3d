// A plug-in library built for another ABI version: loading it must fail, naming the file.
extern "C" __attribute__((visibility("default"))) int ibvs_plugin_abi_version() { return 999; }
extern "C" __attribute__((visibility("default"))) void ibvs_plugin_register(void*) {}
