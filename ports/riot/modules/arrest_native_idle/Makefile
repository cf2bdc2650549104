# RIOT external module "arrest_native_idle" (native boards only): an idle sleep without a lost
# wake-up, replacing RIOT native's pm_set_lowest() at link time (native_idle.c).
include $(RIOTBASE)/Makefile.base
