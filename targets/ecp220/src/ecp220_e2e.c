#include "ecp220_e2e.h"

uint8_t ecp220_crc8_j1850(const uint8_t *data, size_t len)
{
    unsigned crc = 0xFFu;
    size_t i;
    int bit;
    for (i = 0; i < len; i++) {
        crc ^= data[i];
        for (bit = 0; bit < 8; bit++) {
            crc = (crc & 0x80u) ? ((crc << 1) ^ 0x1Du) : (crc << 1);
            crc &= 0xFFu;
        }
    }
    return (uint8_t)(crc ^ 0xFFu);
}

uint8_t ecp220_frame_crc(const uint8_t *payload, size_t len)
{
    return len < 2 ? (uint8_t)0 : ecp220_crc8_j1850(payload + 1, len - 1);
}

void ecp220_protect(uint8_t *payload, size_t len, unsigned counter)
{
    if (len < 2)
        return;
    payload[1] = (uint8_t)((payload[1] & 0xF0u) | (counter & 0x0Fu));
    payload[0] = ecp220_frame_crc(payload, len);
}

void ecp220_seq_reset(ecp220_seq_t *seq)
{
    seq->have_history = 0;
    seq->last_accepted = 0;
    seq->last_seen = 0;
}

ecp220_seq_verdict_t ecp220_seq_check(ecp220_seq_t *seq, unsigned counter)
{
    ecp220_seq_verdict_t v;
    counter &= 0x0Fu;
    if (!seq->have_history) {
        seq->have_history = 1;
        seq->last_accepted = counter;
        seq->last_seen = counter;
        return ECP220_SEQ_FIRST;
    }
    if (counter == seq->last_accepted) {
        v = ECP220_SEQ_REPEATED;
    } else if (counter == ((seq->last_accepted + 1u) & 0x0Fu) ||
               counter == ((seq->last_seen + 1u) & 0x0Fu)) {
        seq->last_accepted = counter;
        v = ECP220_SEQ_OK;
    } else {
        v = ECP220_SEQ_SKIPPED;
    }
    seq->last_seen = counter;
    return v;
}
