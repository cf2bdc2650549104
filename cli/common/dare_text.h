/*
 * Text of the Riccati solver's faults (arrest/dare.h), for the tools: the solver reports a fault
 * as data, the tools print it.
 */
#ifndef ARREST_CLI_DARE_TEXT_H
#define ARREST_CLI_DARE_TEXT_H

#include <stddef.h>

#include "arrest/dare.h"

/**
 * @brief One-line English description of a fault, e.g.
 *        "Q is not symmetric: Q(1,2) = 1 but Q(2,1) = 2". Numbers with 6 significant digits.
 *
 * @param[in]  fault  the fault
 * @param[out] buf    destination, always NUL-terminated when size > 0
 * @param[in]  size   bytes available in buf (160 is enough for every message)
 * @return the length of the message (excluding the NUL); ARREST_ERR_NULL; ARREST_ERR_NOSPACE if
 *         it was truncated
 */
arrest_err_t dare_fault_text(const arrest_dare_fault_t *fault, char *buf, size_t size);

#endif
