// cube2_simavr ELF: CUBE^2's board firmware in simavr, its UART0 on a pseudo-terminal whose name
// it prints; runs in (roughly) real time until interrupted. Try it with
//   cablekit run cube2 --backend serial:/dev/pts/N --realtime --script ...
// (the simulated AVR has no motors behind it: the counts stay still).
#include <time.h>

#include <cstdio>
#include <exception>

#include "avr_board.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: cube2_simavr cube2_board.elf\n");
    return 2;
  }
  try {
    cube2::AvrBoard b(argv[1]);
    std::printf("%s\n", b.ptyName().c_str());
    std::fflush(stdout);
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    for (;;) {
      b.run(1000);  // a millisecond of simulated time per millisecond
      if (b.crashed()) {
        std::fprintf(stderr, "cube2_simavr: the firmware stopped at %.3f s\n", b.time());
        return 1;
      }
      next.tv_nsec += 1000000;
      if (next.tv_nsec >= 1000000000) next.tv_nsec -= 1000000000, ++next.tv_sec;
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cube2_simavr: %s\n", e.what());
    return 1;
  }
}
