//! Where a recording goes: a viewer spawned on 127.0.0.1 (`--rerun`), a
//! running one (`--connect URL`), an .rrd file (`--rrd FILE`); any of them
//! together. A sink that cannot be opened is one line of error; the caller
//! says whether the rest goes on.

use std::net::{TcpStream, ToSocketAddrs};
use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Result, anyhow, bail};
use rerun::blueprint::Blueprint;
use rerun::external::re_uri::ProxyUri;
use rerun::sink::{FileSink, GrpcSink, LogSink};
use rerun::{RecordingStream, RecordingStreamBuilder, SpawnOptions};

/// The application id every travlab recording carries (the viewer keeps
/// one blueprint per application).
pub const APP_ID: &str = "travlab";

/// The port a spawned viewer listens on (Rerun's own default).
pub const SPAWN_PORT: u16 = 9876;

/// The sinks of `travlab train` and `travlab infer`.
#[derive(Clone, Debug, Default, PartialEq, Eq, clap::Args)]
pub struct SinkArgs {
    /// Stream to a Rerun viewer spawned on 127.0.0.1:9876 (the `rerun` of `pip install rerun-sdk==0.36.3`, on PATH).
    #[arg(long)]
    pub rerun: bool,
    /// Stream to a running Rerun viewer, e.g. rerun+http://127.0.0.1:9876/proxy.
    #[arg(long, value_name = "URL")]
    pub connect: Option<String>,
    /// Save the recording to an .rrd file (open it with `rerun FILE.rrd`).
    #[arg(long, value_name = "FILE")]
    pub rrd: Option<PathBuf>,
}

impl SinkArgs {
    pub fn any(&self) -> bool {
        self.rerun || self.connect.is_some() || self.rrd.is_some()
    }
}

/// A recording on the sinks that opened, and why the others did not.
pub struct Opened {
    pub stream: Option<RecordingStream>,
    pub failed: Vec<anyhow::Error>,
}

/// Opens the sinks of `args` for a recording named `name`, laid out by
/// `blueprint`.
pub fn open(args: &SinkArgs, name: &str, blueprint: Blueprint) -> Opened {
    let mut sinks: Vec<Box<dyn LogSink>> = Vec::new();
    let mut failed = Vec::new();
    let mut take = |sink: Result<Box<dyn LogSink>>| match sink {
        Ok(s) => sinks.push(s),
        Err(e) => failed.push(e),
    };
    if args.rerun {
        take(spawn_viewer());
    }
    if let Some(url) = &args.connect {
        take(connect(url));
    }
    if let Some(path) = &args.rrd {
        take(
            FileSink::new(path)
                .map(|s| Box::new(s) as Box<dyn LogSink>)
                .map_err(|e| {
                    anyhow!(
                        "--rrd {}: cannot write it ({})",
                        path.display(),
                        io_cause(&e)
                    )
                }),
        );
    }
    if sinks.is_empty() {
        return Opened {
            stream: None,
            failed,
        };
    }
    let stream = RecordingStreamBuilder::new(APP_ID)
        .recording_name(name)
        .with_blueprint(blueprint)
        .set_sinks(sinks);
    match stream {
        Ok(s) => Opened {
            stream: Some(s),
            failed,
        },
        Err(e) => {
            failed.push(anyhow!("rerun: cannot start the recording: {e}"));
            Opened {
                stream: None,
                failed,
            }
        }
    }
}

/// The OS's reason alone (the sink's message repeats the path).
fn io_cause(e: &rerun::sink::FileSinkError) -> String {
    match e {
        rerun::sink::FileSinkError::CreateFile { source, .. } => source.to_string(),
        other => other.to_string(),
    }
}

/// A viewer of our own, bound to 127.0.0.1 (a spawned viewer listens on
/// every interface unless told), or the one already on the port.
fn spawn_viewer() -> Result<Box<dyn LogSink>> {
    let opts = SpawnOptions {
        port: SPAWN_PORT,
        wait_for_bind: true,
        extra_args: vec!["--bind".into(), "127.0.0.1".into()],
        ..Default::default()
    };
    rerun::spawn(&opts).map_err(|e| match e {
        rerun::SpawnError::ExecutableNotFoundInPath { .. } => anyhow!(
            "--rerun: no `rerun` viewer on PATH (pip install rerun-sdk==0.36.3, or use --rrd FILE)"
        ),
        other => anyhow!("--rerun: cannot spawn the viewer: {other}"),
    })?;
    connect(&format!("rerun+http://127.0.0.1:{SPAWN_PORT}/proxy"))
}

/// A gRPC sink to `url`, once something answers there: the SDK would
/// otherwise retry in silence and drop the data.
fn connect(url: &str) -> Result<Box<dyn LogSink>> {
    let uri: ProxyUri = url.parse().map_err(|e| {
        anyhow!(
            "--connect {url}: not a Rerun proxy URL ({e}; e.g. rerun+http://127.0.0.1:9876/proxy)"
        )
    })?;
    let authority = host_port(url).ok_or_else(|| anyhow!("--connect {url}: no host:port in it"))?;
    let addrs: Vec<_> = authority
        .to_socket_addrs()
        .map_err(|e| anyhow!("--connect {url}: cannot resolve {authority} ({e})"))?
        .collect();
    let reachable = addrs
        .iter()
        .any(|a| TcpStream::connect_timeout(a, Duration::from_secs(2)).is_ok());
    if !reachable {
        bail!(
            "--connect {url}: nobody listens at {authority} (start a viewer with `rerun`, or use --rrd FILE)"
        );
    }
    Ok(Box::new(GrpcSink::new(uri)))
}

/// `host:port` of a `rerun+http://host:port/...` URL (port 9876 unless given).
fn host_port(url: &str) -> Option<String> {
    let rest = url.split_once("://")?.1;
    let authority = rest.split('/').next()?;
    if authority.is_empty() {
        return None;
    }
    let has_port = authority
        .rsplit_once(':')
        .is_some_and(|(_, p)| p.parse::<u16>().is_ok());
    Some(if has_port {
        authority.to_string()
    } else {
        format!("{authority}:{SPAWN_PORT}")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn host_and_port_come_out_of_a_proxy_url() {
        assert_eq!(
            host_port("rerun+http://127.0.0.1:9877/proxy").as_deref(),
            Some("127.0.0.1:9877")
        );
        assert_eq!(
            host_port("rerun+http://localhost/proxy").as_deref(),
            Some("localhost:9876")
        );
        assert_eq!(host_port("no-scheme"), None);
    }

    #[test]
    fn a_url_nobody_listens_on_is_one_clear_error() {
        // Port 1 is privileged and nothing of ours listens there.
        let e = connect("rerun+http://127.0.0.1:1/proxy").err().unwrap();
        assert!(
            e.to_string().contains("nobody listens at 127.0.0.1:1"),
            "{e}"
        );
        let e = connect("http://example").err().unwrap();
        assert!(e.to_string().contains("not a Rerun proxy URL"), "{e}");
    }
}
