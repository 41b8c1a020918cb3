/* interrupt — see interrupt.h. */
#include <signal.h>
#include "interrupt.h"

static volatile sig_atomic_t interrupt_flag = 0;

void tsim_interrupt_request(void) { interrupt_flag = 1; }

int tsim_interrupt_pending(void) { return interrupt_flag != 0; }

void tsim_interrupt_clear(void) { interrupt_flag = 0; }
