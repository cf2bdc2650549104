/*
 * A small MCAP writer (https://mcap.dev/spec, version 0 of the format): one pass, no seeking,
 * uncompressed chunks with their CRC32, a message index per channel after each chunk, and a
 * summary section (schemas, channels, statistics, chunk indexes, summary offsets) that readers
 * such as Foxglove and the `mcap` Python library use for random access.
 *
 * The file is written to PATH.tmp-PID and renamed to PATH by mcap_close(): a reader never sees a
 * half-written recording. Host tools only (allocates, does I/O).
 */
#ifndef ARREST_CLI_MCAP_H
#define ARREST_CLI_MCAP_H

#include <stddef.h>
#include <stdint.h>

/** Most schemas and channels one file declares. */
#define MCAP_MAX_SCHEMAS 8
#define MCAP_MAX_CHANNELS 8
/** A chunk is closed once its records reach this size. */
#define MCAP_CHUNK_BYTES (256u * 1024u)

typedef struct mcap_writer mcap_writer_t;

/** CRC-32 (IEEE 802.3, reflected, the zlib crc32) of len bytes, continuing from crc (0 to
 *  start). */
uint32_t mcap_crc32(uint32_t crc, const void *data, size_t len);

/**
 * Create the temporary file and write the magic and the Header record (profile "" for a custom
 * profile, library: who wrote it). Returns NULL with a message in err.
 */
mcap_writer_t *mcap_open(const char *path, const char *profile, const char *library, char *err,
                         size_t n);

/** Declare a schema (id >= 1): written at once to the data section and again in the summary. */
int mcap_schema(mcap_writer_t *w, uint16_t id, const char *name, const char *encoding,
                const void *data, size_t len, char *err, size_t n);

/** Declare a channel of a declared schema. */
int mcap_channel(mcap_writer_t *w, uint16_t id, uint16_t schema_id, const char *topic,
                 const char *message_encoding, char *err, size_t n);

/** Append one message to the current chunk (closing it when full). Times in ns. */
int mcap_message(mcap_writer_t *w, uint16_t channel_id, uint32_t sequence, uint64_t log_time,
                 uint64_t publish_time, const void *data, size_t len, char *err, size_t n);

/**
 * Close the last chunk, write Data End, the summary, the footer and the closing magic, flush and
 * rename the file into place. Frees w. Returns 0, or -1 with err (the temporary is removed).
 */
int mcap_close(mcap_writer_t *w, char *err, size_t n);

/** Drop the recording: remove the temporary file, free w. */
void mcap_abort(mcap_writer_t *w);

#endif /* ARREST_CLI_MCAP_H */
