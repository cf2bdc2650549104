/* arrest-record --config: the stored configuration of the MCU at the other end of the link. */
#ifndef ARREST_RECORD_CONFIG_H
#define ARREST_RECORD_CONFIG_H

#include <stdint.h>

/**
 * @brief One CONFIG request over the link on fd (a raw terminal, read and write), its answer on
 *        stdout as KEY=VALUE plus the record's generation.
 * @param[in] op   "get" or "set"
 * @param[in] arg  KEY (get) or KEY=VALUE (set); strategy also takes its name
 * @param[in] boot_nonce  the link session's nonce: a new one on every run (arrest/link.h)
 * @return 0 done; 1 no answer within 2 s, an I/O error or the MCU refused it (message on stderr);
 *         2 usage (unknown key, value not a number or out of range: refused before sending)
 */
int record_config(int fd, const char *op, const char *arg, uint32_t boot_nonce);

/** @brief The checks of record_config() made before any I/O. @return 0, or 2 (message made) */
int record_config_check(const char *op, const char *arg);

#endif /* ARREST_RECORD_CONFIG_H */
