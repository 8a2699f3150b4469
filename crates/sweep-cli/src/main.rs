//! `aeroctl`: the command-line front of the aeroctl pipeline (see README for every command).

mod cli;
mod commands;

use anyhow::Result;
use clap::Parser;
use cli::{Cli, Command};

/// One subcommand, one `commands::<name>::run`.
fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Modes(args) => commands::modes::run(args),
        Command::Flutter(args) => commands::flutter::run(args),
        Command::Simulate(args) => commands::simulate::run(args),
        Command::Identify(args) => commands::identify::run(args),
        Command::Arx(args) => commands::arx::run(args),
        Command::Design(args) => commands::design::run(args),
        Command::Hinfsyn(args) => commands::hinfsyn::run(args),
        Command::H2syn(args) => commands::h2syn::run(args),
        Command::Hinfstruct(args) => commands::hinfstruct::run(args),
        Command::Limits(args) => commands::limits::run(args),
        Command::Schedule(args) => commands::schedule::run(args),
        Command::Sweep(args) => commands::sweep::run(args),
        Command::Reproduce(args) => commands::reproduce::run(args),
        Command::ShowScenario(args) => commands::show_scenario::run(args),
    }
}

/// SIGINT and SIGTERM end the run without leaving a partial output set: both are blocked in
/// every thread (threads inherit the mask) and taken by one thread with `sigwait`, which
/// removes this process's staging folders (waiting for a commit in progress) and exits with
/// the shell's `128 + signal` status.
#[cfg(unix)]
fn remove_partial_output_on_signals() {
    // SAFETY: plain POSIX calls on a local, initialized sigset_t, before any thread is spawned.
    let set = unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        libc::sigaddset(&mut set, libc::SIGINT);
        libc::sigaddset(&mut set, libc::SIGTERM);
        libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut());
        set
    };
    std::thread::spawn(move || {
        let mut sig: libc::c_int = 0;
        // SAFETY: `set` is a valid signal set and `sig` a valid out-pointer.
        if unsafe { libc::sigwait(&set, &mut sig) } == 0 {
            sweep_cli::output::remove_live_staging();
            eprintln!("error: interrupted by signal {sig}; no partial output was left");
            std::process::exit(128 + sig);
        }
    });
}

fn main() {
    // Parallel work here is per job (rayon over sweep cases and simulations); faer's own
    // threading of small products only adds overhead (see `lti::sequential_dense_kernels`;
    // a speed setting, the results are the same bits without it).
    lti::sequential_dense_kernels();
    // A panic is a bug, but it still must reach the user as one line, not a backtrace.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("error: internal error: {info}");
    }));
    #[cfg(unix)]
    remove_partial_output_on_signals();
    // Usage errors are one line too (clap's own rendering adds tips and the usage block).
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => e.exit(), // --help, --version
        Err(e) => {
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("error: invalid arguments");
            eprintln!("{first} (see --help)");
            std::process::exit(2);
        }
    };
    match std::panic::catch_unwind(|| run(cli)) {
        Ok(Ok(())) => {}
        Ok(Err(e)) => {
            eprintln!("error: {e:#}");
            std::process::exit(1);
        }
        Err(_) => std::process::exit(101),
    }
}
