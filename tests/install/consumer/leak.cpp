// Must not compile: built against rcac::core only, it includes a control-layer header, which
// rcac::core's include root does not hold (the compiler stops with "No such file").
#include <rcac/control/control.hpp>

int main() { return 0; }
