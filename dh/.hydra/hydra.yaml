hydra:
  run:
    dir: dh
  sweep:
    dir: designs/sweeps/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}
    subdir: ${hydra.job.num}
  launcher:
    _target_: hydra._internal.core_plugins.basic_launcher.BasicLauncher
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params: null
  help:
    app_name: nnfb design
    header: '${hydra.help.app_name} is powered by Hydra.

      '
    footer: 'Powered by Hydra (https://hydra.cc)

      Use --hydra-help to view Hydra specific help

      '
    template: "nnfb design: compute a controller with one of 001's design methods\
      \ and write its design\nfolder (design.json, iterations.parquet, convergence.png).\n\
      \nUsage:  nnfb design [method=NAME] [plant=NAME] [method.KEY=VALUE ...]\n  \
      \      nnfb design -m method.KEY=a,b,c ...   (a sweep over design settings)\n\
      \        nnfb run plant=NAME controller=designed controller.design=FOLDER\n\n\
      Methods: nnfb list method        Plants: nnfb list plant\n\n== Config (override\
      \ any key: key=value) ==\n$CONFIG"
  hydra_help:
    template: 'Hydra (${hydra.runtime.version})

      See https://hydra.cc for more info.


      == Flags ==

      $FLAGS_HELP


      == Configuration groups ==

      Compose your configuration from those groups (For example, append hydra/job_logging=disabled
      to command line)


      $HYDRA_CONFIG_GROUPS


      Use ''--cfg hydra'' to Show the Hydra config.

      '
    hydra_help: ???
  hydra_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][HYDRA] %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
    root:
      level: INFO
      handlers:
      - console
    loggers:
      logging_example:
        level: DEBUG
    disable_existing_loggers: false
  job_logging:
    version: 1
    formatters:
      simple:
        format: '%(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
      file:
        class: logging.FileHandler
        formatter: simple
        filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
    root:
      level: INFO
      handlers:
      - console
      - file
    disable_existing_loggers: false
  env: {}
  mode: RUN
  searchpath: []
  callbacks:
    run_folder:
      _target_: nnfbctl.commands.run_folder.RunFolder
  output_subdir: .hydra
  overrides:
    hydra:
    - hydra.run.dir=dh
    - hydra.mode=RUN
    task:
    - method=opfb_hinf
    - plant=f16
  job:
    name: app
    chdir: false
    override_dirname: method=opfb_hinf,plant=f16
    id: ???
    num: ???
    config_name: design
    env_set: {}
    env_copy: []
    config:
      override_dirname:
        kv_sep: '='
        item_sep: ','
        exclude_keys: []
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: /work/main
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: /work/main/conf
      schema: file
      provider: main
    - path: ''
      schema: structured
      provider: schema
    output_dir: /work/main/dh
    choices:
      method: opfb_hinf
      plant: f16
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: default
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: default
      hydra/sweeper: basic
      hydra/launcher: basic
      hydra/output: default
  verbose: false
