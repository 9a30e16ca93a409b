/* A minimal stand-in for the Arduino Wire library's Wire.h (tests only; the signatures
   are the library's). */
#ifndef WIRE_SHIM_H
#define WIRE_SHIM_H

#include <stddef.h>
#include <stdint.h>

class TwoWire {
public:
    void begin();
    void beginTransmission(uint8_t address);
    uint8_t endTransmission();
    uint8_t requestFrom(uint8_t address, uint8_t quantity);
    size_t write(uint8_t data);
    int available();
    int read();
};

extern TwoWire Wire;

#endif
