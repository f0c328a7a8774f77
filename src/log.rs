//! MCAP logs: schemas, writer, reader.
