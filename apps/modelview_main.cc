// Placeholder entry point; replaced by the CLI11 front end.
#include <cstdio>
int main() { std::puts("modelview"); return 0; }
