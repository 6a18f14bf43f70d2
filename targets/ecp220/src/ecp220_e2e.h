/* End-to-end protection of the ECP 220 CAN frames (see the DBC's general comment):
 * CRC-8 SAE J1850 in byte 0 over bytes 1..DLC-1, 4-bit alive counter in the low nibble of
 * byte 1. Kept free of I/O so the plant, the controller, the offline simulator and the
 * host-side encoding test all protect frames the same way. */
#ifndef ECP220_E2E_H
#define ECP220_E2E_H

#include <stddef.h>
#include <stdint.h>

/* CRC-8 SAE J1850: poly 0x1D, init 0xFF, xorout 0xFF, not reflected. */
uint8_t ecp220_crc8_j1850(const uint8_t *data, size_t len);

/* CRC over bytes 1..len-1 of a frame payload. */
uint8_t ecp220_frame_crc(const uint8_t *payload, size_t len);

/* Writes the counter nibble into byte 1 and then the CRC into byte 0. */
void ecp220_protect(uint8_t *payload, size_t len, unsigned counter);

typedef enum {
    ECP220_SEQ_OK = 0,       /* counter follows the previous one */
    ECP220_SEQ_FIRST,        /* first frame since reset: nothing to compare with, accepted */
    ECP220_SEQ_REPEATED,     /* same counter as the last accepted frame */
    ECP220_SEQ_SKIPPED       /* neither repeated nor the successor */
} ecp220_seq_verdict_t;

/* Alive-counter check of one message stream. A frame is accepted only if its counter is the
 * successor of the last accepted one, or of the last CRC-valid frame seen. The second rule
 * resynchronises one frame after a genuine loss or a sender restart, while an injected stale
 * frame (which updates last_seen but not last_accepted) cannot make the next genuine frame
 * fail. */
typedef struct {
    int have_history;
    unsigned last_accepted;
    unsigned last_seen;
} ecp220_seq_t;

void ecp220_seq_reset(ecp220_seq_t *seq);
ecp220_seq_verdict_t ecp220_seq_check(ecp220_seq_t *seq, unsigned counter);

#endif
