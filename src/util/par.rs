//! Work made in parallel and consumed in order: the writers' and the quality summary's one
//! pattern for long arrays (docs/ARCHITECTURE.md, "Streaming").

/// Chunks `0..count` made by `make` (in parallel, a window of chunks at once) and handed to
/// `take` in order. When there is more than one window, the windows are made on a thread of
/// their own while this one takes the window before, so making and taking overlap; at most
/// two windows are alive at once (on a thread of the pool, in turn). The first error from
/// `take` stops the making.
pub fn ordered<C: Send, E>(
    count: usize,
    make: impl Fn(usize) -> C + Sync,
    mut take: impl FnMut(C) -> Result<(), E>,
) -> Result<(), E> {
    use rayon::prelude::*;
    let window = 4 * rayon::current_num_threads().max(1);
    let made =
        |group: std::ops::Range<usize>| -> Vec<C> { group.into_par_iter().map(&make).collect() };
    // inside the pool (the parts of an assembly meshed in parallel) a worker must not wait on
    // a channel for work the pool itself is to do: with every worker waiting so, none is left
    // to make it (a deadlock on 2 cores). There the windows are made and taken in turn.
    if count <= window || rayon::current_thread_index().is_some() {
        for start in (0..count).step_by(window) {
            for c in made(start..(start + window).min(count)) {
                take(c)?;
            }
        }
        return Ok(());
    }
    std::thread::scope(|sc| {
        let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<C>>(1);
        let made = &made;
        sc.spawn(move || {
            for start in (0..count).step_by(window) {
                // the taker has stopped (an error): nothing more to make
                if tx.send(made(start..(start + window).min(count))).is_err() {
                    return;
                }
            }
        });
        for group in rx {
            for c in group {
                take(c)?;
            }
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_arrive_in_order_and_an_error_stops_them() {
        for count in [0, 1, 7, 100, 1000] {
            let mut seen = vec![];
            ordered(
                count,
                |c| c * 3,
                |c| -> Result<(), ()> {
                    seen.push(c);
                    Ok(())
                },
            )
            .unwrap();
            assert_eq!(seen, (0..count).map(|c| c * 3).collect::<Vec<_>>());
        }
        let mut taken = 0;
        let r = ordered(
            1000,
            |c| c,
            |c| {
                taken += 1;
                if c == 500 {
                    Err(c)
                } else {
                    Ok(())
                }
            },
        );
        assert_eq!(r, Err(500));
        assert_eq!(taken, 501);
    }

    #[test]
    fn every_worker_of_the_pool_may_call_it_at_once() {
        // each worker of the global pool in ordered at the same time (as the parts of an
        // assembly are): none may wait on work only the pool can do. Watched, so that a
        // deadlock fails the test instead of hanging it
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            use rayon::prelude::*;
            let n = 4 * rayon::current_num_threads();
            let sums: Vec<usize> = (0..n)
                .into_par_iter()
                .map(|k| {
                    let mut sum = 0;
                    ordered(
                        5000,
                        |c| c + k,
                        |c| -> Result<(), ()> {
                            sum += c;
                            Ok(())
                        },
                    )
                    .unwrap();
                    sum
                })
                .collect();
            let _ = tx.send((n, sums));
        });
        let (n, sums) = rx
            .recv_timeout(std::time::Duration::from_secs(60))
            .expect("ordered inside the pool did not finish (a deadlock)");
        let want: Vec<usize> = (0..n).map(|k| 5000 * 4999 / 2 + 5000 * k).collect();
        assert_eq!(sums, want);
    }
}
