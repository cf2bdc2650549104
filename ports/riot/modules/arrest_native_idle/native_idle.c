/*
 * The idle thread's sleep on RIOT native, without a lost wake-up.
 *
 * RIOT native emulates interrupts with POSIX signals and sleeps in pause(). Its pm_set_lowest()
 * (cpu/native/periph/pm.c, _native_sleep()) first marks a system call as pending, so that a
 * signal arriving from then on is only queued, and then calls pause(). A signal that arrives
 * between the two (the process preempted there long enough for a short one-shot timer to
 * expire) is queued and never handled: pause() waits for the next signal. On a node whose only
 * signal is its own timer (the beacon: SIGALRM, it receives nothing) that signal never comes,
 * the timer is not re-armed and the process sleeps for ever.
 *
 * This replacement (linked in with -Wl,--wrap=pm_set_lowest, Makefile.include) checks for a
 * queued signal with every signal blocked and waits with sigsuspend(), which unblocks and waits
 * in one step: a signal queued before the check is handled at once, one arriving after it ends
 * the wait. The rest is what RIOT native does after pause(): the queued signals are handled
 * on the way out of the pretended system call.
 */
#include <signal.h>

#include "native_internal.h"

/** The idle thread's sleep, in place of RIOT native's pm_set_lowest(). */
void __wrap_pm_set_lowest(void);

void __wrap_pm_set_lowest(void)
{
    sigset_t all, old;

    /* from here on a signal is queued (native_signal_action), not switched to */
    _native_pending_syscalls_up();
    if (sigfillset(&all) == 0 && sigprocmask(SIG_SETMASK, &all, &old) == 0) {
        if (_native_pending_signals == 0) {
            (void)sigsuspend(&old);
        }
        (void)sigprocmask(SIG_SETMASK, &old, NULL);
    }
    _native_pending_syscalls_down();
    if (_native_pending_signals > 0) {
        /* handle the queued signals (switches to the interrupt context, then schedules) */
        _native_pending_syscalls_up();
        _native_syscall_leave();
    }
}
