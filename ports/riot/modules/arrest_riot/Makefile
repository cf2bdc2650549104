# RIOT external module "arrest_riot": the RIOT glue shared by the beacon and radio applications
# (802.15.4 netif helpers, the beacon format). Thin: no ARREST logic lives here.
include $(RIOTBASE)/Makefile.base
