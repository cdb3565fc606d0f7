# The `inspect` CLI in a small runtime image. Build from the workspace root:
#   docker build -t inspect:latest .
#   docker run --rm -v "$PWD/out:/out" inspect:latest study --targets 10,20 --seeds 2 --out /out/study
#
# Stage 1 builds the release binary; every dependency, CBC included, is built from source, which
# needs only the Rust toolchain and a C/C++ compiler (both in the rust image).
FROM rust:1.95-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked --bin inspect \
    && strip target/release/inspect

# Stage 2: the binary and the shipped scenarios (robot URDF, vehicles). The binary finds the
# default vehicle at the path of the source tree it was built from (/src/scenarios/...), so the
# scenarios are copied to the same place.
FROM debian:bookworm-slim
RUN apt-get update \
    && apt-get install -y --no-install-recommends libstdc++6 libgcc-s1 ca-certificates \
    && rm -rf /var/lib/apt/lists/*
COPY --from=build /src/target/release/inspect /usr/local/bin/inspect
COPY --from=build /src/scenarios /src/scenarios
RUN useradd --create-home --uid 10001 inspect
USER inspect
WORKDIR /home/inspect
ENTRYPOINT ["inspect"]
CMD ["--help"]
